// An experimenter's day, from the pages alone, in Chromium at 1024 × 640,
// against the real server (its token required: no open practice) and the
// SIMULATED catching site: a study made from a template, two subjects
// registered with their consent and scheduled, the first subject's study
// session started from its row — the server makes the live session at the
// protocol's τv — and its operator console link handed, as the page shows
// it, to the subject's console and to leadtime-subject (the simulated
// operator standing in for the person). No trial runs before "ready"; the
// first subject's session is paused and then aborted from the page (abort
// asks first) and the second subject starts at once in a new live session
// and runs to the end.
// Screenshots of the monitor and of the subject's console go to the CI
// artifacts (tests/browser/artifacts/study-day-*.png).
//
// Run from tests/: node --test browser/study_day.test.mjs

import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { describe, test } from 'node:test';
import { browserFixture, saveScreenshot } from '../lib/console_page.mjs';
import { ChildProcess, requireExecutable } from '../lib/processes.mjs';
import * as stack from '../lib/stack.mjs';
import { query } from '../lib/sqlite.mjs';

const { api, buildDir, HANG_MS, repoRoot, SUITE_HANG_MS, TEST_HANG_MS, waitFor } = stack;
const VIEWPORT = { width: 1024, height: 640 };
const TAU_V_MS = 20; // the protocol's, not the server's default 100 ms
const INSTRUCTIONS = 'Catch each ball with the can. Bring the can to the yellow marker between throws.';
const subjectBinary = path.join(buildDir, 'tests', 'subject', 'leadtime-subject');
// A short Experiment 3: uninformed subjects, systems A and C, a practice throw first.
const template = {
  format: 'leadtime-protocol 1', name: 'study-day', title: 'A short Experiment 3', task: 'catching',
  robot: 'real', instruction: 'uninformed', balls: 'live', counterbalance: true,
  launcher_pattern: 'shared/data/throw-patterns/catching-window.throws', virtual_delay_ms: TAU_V_MS,
  display: { instructions: INSTRUCTIONS },
  // The rest after the practice throw is when the experimenter pauses the first subject's run.
  familiarisation: { practice_trials: 1, pause_s: 30, pause_message: 'Pause: the balls are being collected' },
  defaults: { practice_trials: 0, recorded_sets: 1, trials_per_set: 2, pause_s: 0 },
  conditions: [{ system: 'A' }, { system: 'C' }],
};
const TRIALS = 5;
const SUBJECTS = [
  { code: 'D01', name: 'Ada Example', age: '31', sex: 'female', consent: '2026-12-01' },
  { code: 'D02', name: 'Ben Example', age: '45', sex: 'male', consent: '2026-12-02' },
];

describe('a study day from the pages alone (two subjects, one after the other)', { timeout: SUITE_HANG_MS }, () => {
  let baseUrl;
  let token;
  let dbPath;
  const { withLogs, requireSetup, track, newPage } = (() => {
    const f = browserFixture(async (fx) => {
      requireExecutable(subjectBinary, 'leadtime-subject');
      const protocols = fx.tempDir();
      fs.writeFileSync(path.join(protocols, 'study-day.json'), JSON.stringify(template));
      const map = path.join(repoRoot, 'shared', 'data', 'maps', 'catching.map');
      // The study data need the token: the server as a lab runs it, without open practice.
      const started = await stack.startStack({ agentArgs: ['--map', map], serverArgs: ['--map', map, '--protocols', protocols] });
      fx.onCleanup(() => fs.rmSync(started.tmp, { recursive: true, force: true }));
      fx.track(started.agent.agent);
      fx.track(started.server);
      ({ baseUrl, token, dbPath } = started);
    });
    return f;
  })();

  const trialsOf = (studySessionId) => query(dbPath, `SELECT t.id, t.state, t.started_at_ns, t.ended_at_ns FROM trials t
    JOIN blocks b ON b.id = t.block_id WHERE b.study_session_id = ${studySessionId} ORDER BY t.id`);
  const readyAt = (sessionId) => query(dbPath, `SELECT min(at_ns) AS at FROM events WHERE session_id = ${sessionId} AND kind = 'operator_ready'`)[0].at;

  // The simulated operator, handed the link exactly as the page shows it.
  const startSubject = (joinUrl, seed) => track(new ChildProcess(`subject ${seed}`, subjectBinary,
    ['--join-url', joinUrl, '--skill', 'expert', '--seed', String(seed)]));

  test('the experimenter runs two subjects back to back; no trial runs before ready; the live τv is the protocol\'s', { timeout: TEST_HANG_MS }, () => withLogs(async () => {
    requireSetup();
    const page = await newPage({ viewport: VIEWPORT, label: 'experimenter' });
    const text = async (selector) => (await page.textContent(selector)).trim();
    await page.goto(`${baseUrl}/experimenter.html?token=${token}`);
    await page.waitForSelector('#role[data-role=experimenter]');

    // The study, from the template.
    await page.fill('#study-form [data-field=name]', 'study day');
    await page.selectOption('#study-form [data-field=protocol]', 'study-day');
    await page.click('#study-form button[type=submit]');
    await page.waitForSelector('#study-name');
    const study = (await api(baseUrl, 'GET', '/api/studies')).json.studies.find((s) => s.name === 'study day');
    assert.equal(await text('#protocol-summary dd[data-row="per subject"]'), `${TRIALS} trials, 4 recorded`);

    // Two subjects, each with their identity and consent date, registered from the form.
    for (const s of SUBJECTS) {
      await page.fill('#subject-form [data-field=code]', s.code);
      await page.fill('#subject-form [data-field=age]', s.age);
      await page.selectOption('#subject-form [data-field=sex]', s.sex);
      await page.fill('#subject-form [data-field="identity.full_name"]', s.name);
      await page.fill('#subject-form [data-field="identity.consent_given_at"]', s.consent);
      await page.click('#subject-form button[type=submit]');
      await page.waitForSelector(`#subjects-table tr[data-code=${s.code}]`);
    }
    const subjects = (await api(baseUrl, 'GET', `/api/studies/${study.id}/subjects`)).json.subjects;
    assert.deepEqual(subjects.map((s) => s.code), SUBJECTS.map((s) => s.code));

    // Both scheduled from the page.
    for (const s of subjects) {
      await page.selectOption('#schedule-form [data-field=subject_id]', String(s.id));
      await page.click('#schedule-form button[type=submit]');
      await page.waitForFunction((code) => document.querySelector('#schedule-result')?.textContent.includes(` for ${code}:`), s.code);
    }
    const scheduled = await waitFor(async () => {
      const list = (await api(baseUrl, 'GET', `/api/studies/${study.id}/sessions`)).json.sessions;
      return list.length === 2 ? list.sort((a, b) => a.id - b.id) : null;
    }, HANG_MS, 'two study sessions scheduled');

    const liveSessions = [];
    for (const [i, studySession] of scheduled.entries()) {
      const row = `#sessions-table tr[data-study-session-id="${studySession.id}"]`;
      await page.click(`${row} button[data-action=start]`);
      await page.waitForSelector(`${row}[data-state=running]`);
      // The start made the live session; the monitor shows its operator console link whole, to copy.
      const link = await page.waitForSelector('#monitor-console-link');
      const joinUrl = new URL(await link.getAttribute('href'), baseUrl).href;
      const sessionId = Number(new URL(joinUrl).searchParams.get('session'));
      assert.ok(!liveSessions.includes(sessionId), `a new live session for subject ${i + 1}`);
      liveSessions.push(sessionId);
      assert.match(joinUrl, new RegExp(`/\\?session=${sessionId}&token=[0-9a-f]{64}$`));
      await page.waitForSelector('#copy-join-link');

      // The protocol decides the session: its τv, in the API, the provenance and the monitor.
      const live = (await api(baseUrl, 'GET', `/api/sessions/${sessionId}`)).json;
      assert.equal(live.virtual_delay_ms, TAU_V_MS);
      assert.equal(live.provenance.tau_v_ms, TAU_V_MS);
      await page.waitForFunction((ms) => document.querySelector('#monitor-tau')?.textContent.includes(`${ms} ms`), TAU_V_MS);

      // Nobody at the controls: the monitor says so, and no trial starts.
      await page.waitForFunction(() => /no operator|nobody/i.test(document.querySelector('#monitor-connected')?.textContent ?? ''));
      assert.equal((await api(baseUrl, 'GET', `/api/sessions/${sessionId}`)).json.trial?.state, 'waiting_operator');

      // The subject's console, opened with the link: the instructions and Ready, at 1024 × 640.
      const subjectPage = await newPage({ viewport: VIEWPORT, label: `subject ${i + 1} console` });
      await subjectPage.goto(joinUrl);
      await subjectPage.waitForSelector('#instructions:not([hidden])');
      assert.equal((await subjectPage.textContent('#instructions-text')).trim(), INSTRUCTIONS);
      await subjectPage.waitForSelector('#ready-button:not([disabled])');
      assert.equal(await subjectPage.isHidden('#hud-grid'), true, 'no technical HUD for the subject');
      assert.equal(await subjectPage.isHidden('#experimenter-link'), true, 'no link to the experimenter pages');
      await page.waitForFunction(() => /1 operator|connected: 1|1 connected/i.test(document.querySelector('#monitor-connected')?.textContent ?? ''));
      if (i === 0) await saveScreenshot(subjectPage, 'study-day-subject-instructions');
      assert.equal(trialsOf(studySession.id).filter((t) => t.started_at_ns !== null).length, 0, 'no trial before ready');

      // The simulated operator joins from the same link and says ready; the run starts.
      const subject = startSubject(joinUrl, 11 + i);
      await waitFor(() => readyAt(sessionId) !== null || subject.exit, HANG_MS, 'the subject to say ready');
      assert.equal(subject.exit, null, subject.report());
      const ready = readyAt(sessionId);
      const firstStarted = await waitFor(() => trialsOf(studySession.id).find((t) => t.started_at_ns !== null), HANG_MS, 'a trial to start');
      const started = trialsOf(studySession.id).filter((t) => t.started_at_ns !== null);
      assert.ok(started.every((t) => t.started_at_ns > ready),
        `every trial started after ready (${ready}): ${started.map((t) => t.started_at_ns).join(', ')}`);
      assert.ok(firstStarted.started_at_ns > ready);

      if (i === 0) {
        // In the rest after the practice throw the experimenter pauses from the page: the run holds.
        // (Nothing slow before the click: the rest lasts pause_s, and a screenshot rendered in
        // software on a busy machine had taken longer, so the run had ended and the pause was refused.)
        await waitFor(() => trialsOf(studySession.id).some((t) => t.state === 'completed'), TEST_HANG_MS, 'a trial to end');
        await page.click(`${row} button[data-action=pause]`);
        await page.waitForSelector(`${row}[data-state=paused]`);
        await waitFor(async () => (await api(baseUrl, 'GET', `/api/sessions/${sessionId}`)).json.trial?.state === 'paused', HANG_MS, 'the run to hold');
        const held = trialsOf(studySession.id).filter((t) => t.state === 'completed').length;
        await page.waitForFunction((n) => Number(document.querySelector('#monitor-progress')?.dataset.completed) === n, held);
        await page.waitForSelector('#monitor-state[data-state=paused]');
        await saveScreenshot(page, 'study-day-monitor');
        assert.ok(held >= 1 && held < TRIALS, `${held} of ${TRIALS} trials done when paused`);
        // Abort asks first; confirmed with a reason, the live session ends and the agent is free.
        await page.click(`${row} button[data-action=abort]`);
        await page.waitForSelector(`tr[data-abort-of="${studySession.id}"]`);
        assert.equal((await api(baseUrl, 'GET', `/api/study-sessions/${studySession.id}`)).json.state, 'paused', 'nothing sent before the yes');
        await page.fill(`tr[data-abort-of="${studySession.id}"] input`, 'the subject felt unwell');
        await page.click(`tr[data-abort-of="${studySession.id}"] button[data-action=confirm-abort]`);
        await page.waitForSelector(`${row}[data-state=aborted]`);
        await waitFor(async () => (await api(baseUrl, 'GET', `/api/sessions/${sessionId}`)).json.status === 'ended', HANG_MS, 'the live session to end');
        const exit = await subject.exited;
        assert.equal(exit.code, 0, `the simulated operator ends with the session\n${subject.report()}`);
        const notes = (await api(baseUrl, 'GET', `/api/study-sessions/${studySession.id}/notes`)).json.notes;
        assert.ok(notes.some((n) => n.text === 'aborted: the subject felt unwell'), JSON.stringify(notes));
      } else {
        // The subject's view once the trials run (the practice throw, or the rest after it).
        await waitFor(() => trialsOf(studySession.id).some((t) => t.state === 'running' || t.state === 'completed'), HANG_MS, 'a trial to run');
        await saveScreenshot(subjectPage, 'study-day-subject-console');
        // The second subject's study session runs to its end; its live session ends with it.
        await page.waitForSelector(`${row}[data-state=completed]`, { timeout: TEST_HANG_MS });
        const done = (await api(baseUrl, 'GET', `/api/study-sessions/${studySession.id}`)).json;
        assert.deepEqual(done.progress, { trials: TRIALS, completed: TRIALS });
        await waitFor(async () => (await api(baseUrl, 'GET', `/api/sessions/${sessionId}`)).json.status === 'ended', HANG_MS, 'the live session to end');
        const all = trialsOf(studySession.id);
        assert.ok(all.every((t) => t.started_at_ns > ready), 'every trial of the second subject after its ready');
        await saveScreenshot(page, 'study-day-completed');
        const exit = await subject.exited;
        assert.equal(exit.code, 0, subject.report());
      }
      await subjectPage.close();
    }
    // The page is usable at 1024 × 640: nothing wider than the window.
    assert.ok(await page.evaluate(() => document.scrollingElement.scrollWidth) <= VIEWPORT.width);
  }));
});
