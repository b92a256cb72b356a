// The experimenter pages in Chromium against the real server and the
// simulated catching agent: the token (and the server refusing it), a study
// made from a template, a subject registered (a bad age named at its
// field), a session scheduled and started in a live catching session, its
// progress in the monitor with the console embedded watching (its watch link), the trials
// with their outcomes (a miss shown as a miss), the catch-rate bar of the
// subject, the redo button where the server allows it, the export in one
// click, a second subject started once the first's live session is ended
// from the monitor, abort asked with a reason, the join link re-issued from
// another tab, each refusal beside the action that caused it, times in the
// experimenter's time zone, and the pages at 1024 × 640 without sideways
// scrolling. Answers a test needs that the server gives only by chance (a
// refusal, an export's progress, a new join link) are played by page.route
// with the shapes the API has.
//
// Run from tests/: node --test --test-concurrency=1 browser/experimenter.test.mjs

import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { execFileSync } from 'node:child_process';
import { describe, test } from 'node:test';
import { browserFixture, saveScreenshot } from '../lib/console_page.mjs';
import { api, HANG_MS, repoRoot, SUITE_HANG_MS, TEST_HANG_MS, waitFor } from '../lib/stack.mjs';
import { openReadyOperator } from '../lib/ready_operator.mjs';
import { CONSENT_DATE, consentedSubject } from '../lib/subjects.mjs';

let TOKEN; // the test server's experimenter token
const TRIALS = 3;
// The automatic catcher catches with nobody at the console, so the trials run by themselves.
const template = {
  format: 'leadtime-protocol 1', name: 'browser-auto', title: 'Automatic catching, three throws', task: 'catching',
  launcher_pattern: 'shared/data/throw-patterns/catching-window.throws', counterbalance: false, virtual_delay_ms: 100,
  conditions: [{ system: 'automatic', practice_trials: 0, recorded_sets: 1, trials_per_set: TRIALS, pause_s: 0 }],
};
// The embedded console draws with software WebGL on the page's own thread,
// so the page's updates can lag by seconds on a loaded machine.
// Counts every message any WebSocket of the page (the embedded console too) sends.
const countSends = `(() => {
  const send = WebSocket.prototype.send;
  window.__sendsAll = 0;
  WebSocket.prototype.send = function countedSend(data) { window.__sendsAll += 1; return send.call(this, data); };
})()`;
const json = (status, body) => ({ status, contentType: 'application/json', body: JSON.stringify(body) });
// Every value the page writes under the token's key, so a token it took without asking the server shows.
const recordTokenWrites = `(() => {
  const set = Storage.prototype.setItem;
  window.__tokenWrites = [];
  Storage.prototype.setItem = function recordedSetItem(key, value) {
    if (key === 'leadtime.experimenterToken') window.__tokenWrites.push(value);
    return set.call(this, key, value);
  };
})()`;

describe('experimenter pages', { timeout: SUITE_HANG_MS }, () => {
  let page;
  let baseUrl;
  let dbPath;
  let studyId;
  let subjectId;
  let studySessionId;
  let newPage;
  const { withLogs, requireSetup, errors } = browserFixture(async (f) => {
    const protocols = f.tempDir();
    fs.writeFileSync(path.join(protocols, 'browser-auto.json'), JSON.stringify(template));
    const map = path.join(repoRoot, 'shared', 'data', 'maps', 'catching.map');
    const stack = await f.startStack({ agentArgs: ['--map', map], serverArgs: ['--map', map, '--protocols', protocols] });
    baseUrl = stack.baseUrl;
    TOKEN = stack.token;
    dbPath = stack.dbPath;
    page = await f.newPage({ viewport: { width: 1280, height: 1400 }, label: 'experimenter', initScripts: [countSends, recordTokenWrites] });
    newPage = (options) => f.newPage(options);
  });

  const text = async (selector) => (await page.textContent(selector)).trim();
  // The monitor's live session ended: by the server, or with the monitor's
  // button, which asks first and ends nothing until the yes.
  async function endLiveSession(sessionId) {
    await page.waitForFunction(() => document.querySelector('#monitor-live-status')?.dataset.status === 'ended' || document.querySelector('#end-live-session'));
    if (await page.$('#end-live-session')) {
      await page.click('#end-live-session');
      await page.waitForSelector('#confirm-end-session');
      assert.equal((await api(baseUrl, 'GET', `/api/sessions/${sessionId}`)).json.status, 'active', 'nothing ended before the yes');
      await page.click('#confirm-end-session');
    }
    await page.waitForSelector('#monitor-live-status[data-status=ended]');
    assert.equal((await api(baseUrl, 'GET', `/api/sessions/${sessionId}`)).json.status, 'ended');
  }

  test('asks for the token, shows an observer the write controls disabled, and keeps the token for the tab', () => withLogs(async () => {
    requireSetup();
    await page.goto(`${baseUrl}/experimenter.html`);
    await page.waitForSelector('#token-form:not([hidden])');
    // Without a token nothing of the study data shows.
    assert.equal(await text('#role'), 'no token');
    await page.waitForSelector('#needs-token');
    assert.equal(await page.$('#study-form'), null);
    // An observer token in the page's link: taken for the tab, and out of the address bar.
    const observer = (await api(baseUrl, 'POST', '/api/observer-tokens', { label: 'browser observer' })).json;
    await page.goto(`${baseUrl}${observer.url}`);
    await page.waitForSelector('#role[data-role=observer]');
    assert.equal(await text('#role'), 'observer: read-only');
    assert.equal(new URL(page.url()).search, '');
    assert.equal(await page.evaluate(() => sessionStorage.getItem('leadtime.experimenterToken')), observer.token);
    assert.equal(await page.isHidden('#observer-tokens'), true, 'an observer makes no observer tokens');
    await page.waitForSelector('#study-form button[type=submit]');
    // The page draws its forms again when its role changes: wait for the observer's.
    await page.waitForSelector('#study-form button[type=submit][disabled]');
    assert.equal(await page.getAttribute('#study-form button[type=submit]', 'title'), 'observer: read-only');
    // The observer's token forgotten, the experimenter's given.
    await page.click('#token-button');
    await page.waitForSelector('#token-form:not([hidden])');
    await page.fill('#token-input', TOKEN);
    await page.click('#token-form button[type=submit]');
    await page.waitForSelector('#token-form', { state: 'hidden' });
    assert.equal(await text('#role'), 'experimenter');
    assert.equal(await page.evaluate(() => sessionStorage.getItem('leadtime.experimenterToken')), TOKEN);
    // The forms are drawn again with their write controls on once the page has the token.
    await page.waitForSelector('#study-form button[type=submit]:not([disabled])');
    // Reloaded, the tab keeps it: not asked again.
    await page.reload();
    await page.waitForSelector('#study-form');
    assert.equal(await page.isHidden('#token-form'), true);
    assert.equal(await text('#role'), 'experimenter');
  }));

  test('a refused token (403, then 401) brings the form back with the server\'s message', () => withLogs(async () => {
    requireSetup();
    const seen = [];
    let answer = json(403, { error: 'the experimenter token is wrong' });
    await page.route('**/api/studies', (route) => {
      if (route.request().method() !== 'POST') return route.fallback();
      seen.push(route.request().headers().authorization);
      return route.fulfill(answer);
    });
    await page.fill('#study-form [data-field=name]', 'refused');
    await page.click('#study-form button[type=submit]');
    await page.waitForSelector('#token-form:not([hidden])');
    assert.equal(await text('#token-error'), 'token refused: the experimenter token is wrong');
    assert.equal(await text('#role'), 'no token');
    await page.waitForSelector('#needs-token');
    assert.equal(await page.evaluate(() => sessionStorage.getItem('leadtime.experimenterToken')), null);
    // A token the server does not know is refused at once (GET /api/access), and never taken.
    const writesBefore = await page.evaluate(() => window.__tokenWrites.length);
    await page.fill('#token-input', 'another-token');
    await page.click('#token-form button[type=submit]');
    await page.waitForSelector('#token-error:not([hidden])');
    assert.equal(await text('#token-error'), 'token refused: the token is neither the experimenter\'s nor an observer token');
    assert.equal(await text('#role'), 'no token');
    assert.deepEqual(await page.evaluate((n) => window.__tokenWrites.slice(n), writesBefore), [], 'the refused token was never stored');
    assert.equal(await page.isHidden('#token-form'), false, 'the form stays for another try');
    // The right token again, and the server wanting one (401) on the write.
    answer = json(401, { error: 'writes need Authorization: Bearer <experimenter token>' });
    await page.fill('#token-input', TOKEN);
    await page.click('#token-form button[type=submit]');
    await page.waitForSelector('#study-form button[type=submit]:not([disabled])', { timeout: 5000 });
    await page.fill('#study-form [data-field=name]', 'refused');
    await page.click('#study-form button[type=submit]');
    await page.waitForSelector('#token-form:not([hidden])');
    assert.equal(await text('#token-error'), 'token needed: writes need Authorization: Bearer <experimenter token>');
    assert.deepEqual(seen, [`Bearer ${TOKEN}`, `Bearer ${TOKEN}`]);
    await page.unroute('**/api/studies');
    await page.fill('#token-input', TOKEN);
    await page.click('#token-form button[type=submit]');
    await page.waitForSelector('#token-form', { state: 'hidden' });
    assert.equal((await api(baseUrl, 'GET', '/api/studies')).json.studies.length, 0, 'nothing was made');
  }));

  test('makes a study from a template; its protocol summary; archived studies are marked', () => withLogs(async () => {
    requireSetup();
    // Another study, archived, through the API.
    const old = (await api(baseUrl, 'POST', '/api/studies', { name: 'old pilot', protocol: 'browser-auto' })).json;
    assert.equal((await api(baseUrl, 'POST', `/api/studies/${old.id}/archive`)).status, 200);
    await page.reload();
    await page.waitForSelector(`li[data-study-id="${old.id}"]`);
    assert.equal(await text(`li[data-study-id="${old.id}"] .badge-archived`), 'archived');
    assert.match(await page.textContent('#study-form [data-field=protocol]'), new RegExp(`browser-auto \\(${TRIALS} trials per subject\\)`));
    await page.fill('#study-form [data-field=name]', 'catching in the browser');
    await page.selectOption('#study-form [data-field=protocol]', 'browser-auto');
    await page.fill('#study-form [data-field=seed]', '42');
    await page.click('#study-form button[type=submit]');
    await page.waitForSelector('#study-name');
    assert.equal(await text('#study-name'), 'catching in the browser');
    const studies = (await api(baseUrl, 'GET', '/api/studies')).json.studies;
    const made = studies.find((s) => s.name === 'catching in the browser');
    assert.equal(made.seed, 42);
    studyId = made.id;
    assert.equal(await page.evaluate(() => location.hash), `#study=${studyId}`);
    assert.equal(await text('#protocol-summary dd[data-row="per subject"]'), `${TRIALS} trials, ${TRIALS} recorded`);
    assert.equal(await text('#protocol-summary dd[data-row="conditions"]'), 'automatic');
    assert.equal(await text('#protocol-summary dd[data-row="instruction"]'), 'uninformed');
    assert.equal(await text('#protocol-summary dd[data-row="robot"]'), 'simulated');
    assert.equal(await text('#protocol-summary dd[data-row="balls"]'), 'live');
    // What this site runs is its agent's word, known once a session has heard from it.
    await page.waitForFunction(() => document.querySelector('#site-robot')?.textContent !== '…');
    assert.equal(await text('#site-robot'), 'not known until a session has run');
    assert.equal(await text('#blocks-table tr[data-block="automatic"] td:nth-child(3)'), String(TRIALS));
    // No trials yet: the plots say what is missing.
    assert.equal(await text('[data-plot=rates]'), 'no catch rate yet: no recorded trial has a throw outcome');
  }));

  test('registers a subject: a bad age is named at its field, then the subject is listed', () => withLogs(async () => {
    requireSetup();
    await page.fill('#subject-form [data-field=code]', 'P01');
    await page.fill('#subject-form [data-field=age]', '3');
    await page.selectOption('#subject-form [data-field=handedness]', 'left');
    await page.fill('#subject-form [data-field="familiarity.ball_sports"]', '3');
    await page.fill('#subject-form [data-field="identity.full_name"]', 'Ada Example');
    // The study's protocol is not anonymous: sex and a consent date too (tests/browser/experimenter_consent.test.mjs).
    await page.selectOption('#subject-form [data-field=sex]', 'female');
    await page.fill('#subject-form [data-field="identity.consent_given_at"]', CONSENT_DATE);
    await page.click('#subject-form button[type=submit]');
    await page.waitForSelector('[data-error-for=age]:not([hidden])');
    assert.equal(await text('[data-error-for=age]'), "field 'age' must be a whole number from 5 to 120");
    assert.equal(await page.getAttribute('#subject-form [data-field=age]', 'aria-invalid'), 'true');
    assert.equal((await api(baseUrl, 'GET', `/api/studies/${studyId}/subjects`)).json.subjects.length, 0);
    await page.fill('#subject-form [data-field=age]', '27');
    await page.click('#subject-form button[type=submit]');
    await page.waitForSelector('#subjects-table tr[data-code=P01]');
    const subject = (await api(baseUrl, 'GET', `/api/studies/${studyId}/subjects`)).json.subjects[0];
    subjectId = subject.id;
    assert.deepEqual([subject.age, subject.handedness, subject.familiarity.ball_sports], [27, 'left', 3]);
    assert.equal(await text('#subjects-table tr[data-code=P01] td:nth-child(2)'), '27');
    // The identity only on request.
    assert.equal(await page.$(`tr[data-identity-of="${subjectId}"]`), null);
    await page.click('#subjects-table tr[data-code=P01] button:has-text("identity")');
    await page.waitForSelector(`tr[data-identity-of="${subjectId}"]`);
    assert.match(await text(`tr[data-identity-of="${subjectId}"]`), /identity: Ada Example/);
  }));

  test('schedules a session, starts it in a live session and watches it run to the end', { timeout: TEST_HANG_MS }, () => withLogs(async () => {
    requireSetup();
    await page.selectOption('#schedule-form [data-field=subject_id]', String(subjectId));
    await page.click('#schedule-form button[type=submit]');
    await page.waitForSelector('#schedule-result');
    const scheduled = (await api(baseUrl, 'GET', `/api/studies/${studyId}/sessions`)).json.sessions[0];
    studySessionId = scheduled.id;
    // The seed the server derives from the study's and the subject's.
    assert.equal(scheduled.seed, (42 * 1000003 + subjectId) & 0x7fffffff);
    assert.equal(await text('#schedule-result'),
      `study session ${studySessionId} for P01: order automatic (Latin square row 0), seed ${scheduled.seed}, ${TRIALS} trials`);
    const row = `#sessions-table tr[data-study-session-id="${studySessionId}"]`;
    const enabled = async () => {
      const out = {};
      for (const a of ['start', 'pause', 'resume', 'abort', 'cancel']) out[a] = !(await page.isDisabled(`${row} button[data-action=${a}]`));
      return out;
    };
    assert.deepEqual(await enabled(), { start: true, pause: false, resume: false, abort: false, cancel: true });

    await page.click(`${row} button[data-action=start]`);
    // The subject opens the link the page shows: an operator who says ready (no trial starts before).
    await page.waitForSelector('#monitor-console-link');
    const join = new URLSearchParams((await page.getAttribute('#monitor-console-link', 'href')).replace(/^\/\?/, ''));
    const operator = await openReadyOperator(baseUrl.replace(/^http/, 'ws'), { id: Number(join.get('session')), join_token: join.get('token') });
    // Paused while a trial before the last runs (through the API, at once:
    // the page's monitor polls once a second), the session holds after that
    // trial, so the live view and the numbers stay still while they are checked.
    const runningTrial = await waitFor(async () => (await api(baseUrl, 'GET', `/api/studies/${studyId}/trials`)).json.trials
      .find((t) => t.state === 'running'), TEST_HANG_MS, 'a trial to run', 20);
    assert.ok(runningTrial.number < TRIALS, `trial ${runningTrial.number} of ${TRIALS} runs already: too late to pause before the last`);
    assert.equal((await api(baseUrl, 'POST', `/api/study-sessions/${studySessionId}/pause`)).status, 200);
    await page.waitForSelector('#monitor-progress');
    const started = (await api(baseUrl, 'GET', `/api/study-sessions/${studySessionId}`)).json;
    assert.ok(Number.isInteger(started.session_id), 'started in a live session');
    // The operator's link carries the live session's join token, which only this page was told.
    assert.match(await page.getAttribute('#monitor-console-link', 'href'), new RegExp(`^/\\?session=${started.session_id}&token=[0-9a-f]{64}$`));
    // The monitor made the live session's watch link, shows it to copy, and embeds the console with it.
    const watch = await waitFor(async () => {
      const r = await api(baseUrl, 'GET', `/api/sessions/${started.session_id}/watch-link`);
      return r.json?.watch_token ? r.json : null;
    }, 10000, 'the watch link');
    await page.waitForSelector('#monitor-frame');
    assert.equal(await page.getAttribute('#monitor-frame', 'src'), watch.watch_url);
    assert.match(watch.watch_url, new RegExp(`^/\\?session=${started.session_id}&watch=[0-9a-f]{64}$`));
    assert.equal(await page.getAttribute('#monitor-watch-link', 'href'), `${baseUrl}${watch.watch_url}`);
    assert.equal(await page.getAttribute('#copy-watch-link', 'data-copy'), `${baseUrl}${watch.watch_url}`);
    // The subject's link shown whole, to copy, on a line of its own rather than squeezed into a column.
    const joinUrl = await page.getAttribute('#monitor-console-link', 'href');
    assert.equal(await text('#monitor-console-link'), `${baseUrl}${joinUrl}`);
    assert.equal(await page.getAttribute('#copy-join-link', 'data-copy'), `${baseUrl}${joinUrl}`);
    // (Measured in one go: the monitor draws its rows again at each poll.)
    const linkWidth = await (await page.waitForFunction(() => document.querySelector('#monitor-console-link')?.getBoundingClientRect().width || false)).jsonValue();
    assert.ok(linkWidth > 500, `the join link is ${linkWidth} px wide`);
    // The live session's own τv beside the protocol's, its robot as its agent says, and who is connected.
    const liveSession = (await api(baseUrl, 'GET', `/api/sessions/${started.session_id}`)).json;
    await page.waitForSelector('#monitor-tau[data-live]');
    assert.equal(Number(await page.getAttribute('#monitor-tau', 'data-live')), liveSession.virtual_delay_ms);
    assert.equal(await page.getAttribute('#monitor-tau', 'data-protocol'), String(template.virtual_delay_ms));
    assert.match(await text('#monitor-tau'), new RegExp(`^live session ${liveSession.virtual_delay_ms.toFixed(0)} ms · protocol ${template.virtual_delay_ms} ms`));
    assert.equal(liveSession.simulated_robot, true);
    assert.equal(await text('#monitor-robot'), 'simulated robot (the agent says so)');
    // The embedded console observes; the operator who said ready operates.
    await page.waitForSelector('#monitor-connected[data-observers="1"]');
    assert.equal(await page.getAttribute('#monitor-connected', 'data-operators'), '1');

    await page.waitForSelector(`${row}[data-state=paused]`);
    assert.deepEqual(await enabled(), { start: false, pause: false, resume: true, abort: true, cancel: false });
    await page.waitForSelector('#monitor-state[data-state=paused]');
    // The running trial ended; the next waits for the resume at the home position.
    await waitFor(async () => (await api(baseUrl, 'GET', `/api/sessions/${started.session_id}`)).json.trial?.message === 'The experimenter paused the session',
      HANG_MS, 'the runner to hold before the next trial');
    await page.waitForFunction(() => /paused/.test(document.querySelector('#monitor-trial')?.textContent ?? ''));
    // The monitor polls the study session and the live session apart: one poll
    // may see the trial view paused before the trial's end is counted.
    await page.waitForFunction((k) => Number(document.querySelector('#monitor-progress')?.dataset.completed) === k, runningTrial.number);
    const shown = await page.evaluate(() => {
      const p = document.querySelector('#monitor-progress');
      return { completed: Number(p.dataset.completed), text: p.textContent.trim(), value: p.querySelector('progress').value, max: p.querySelector('progress').max };
    });
    const k = runningTrial.number;
    assert.deepEqual(shown, { completed: k, text: `${k} of ${TRIALS} trials (${Math.round((100 * k) / TRIALS)}%)`, value: k, max: TRIALS });
    assert.equal(await text('#monitor-block'), '1 of 1 · automatic · system automatic · display');
    assert.equal(await text('#monitor-trial'), `trial ${k + 1} of ${TRIALS} · paused · The experimenter paused the session`);
    const ended = (await api(baseUrl, 'GET', `/api/studies/${studyId}/trials`)).json.trials.slice(0, k).reverse();
    assert.deepEqual(await page.$$eval('#monitor-outcomes li', (els) => els.map((e) => e.textContent)),
      ended.map((t) => `trial ${t.number} (automatic, set 1): ${t.outcome.caught ? 'caught' : 'missed'}, closest ${(100 * t.outcome.closest_m).toFixed(1)} cm`));

    // The embedded console observes: it receives state frames, sends nothing, and says so.
    const frame = page.frame({ url: /watch=/ });
    await frame.waitForFunction(() => window.leadtime?.statesReceived > 10);
    assert.equal(await frame.evaluate(() => window.leadtime.observing), true);
    assert.equal((await frame.textContent('#input')).trim(), 'observing');
    assert.equal(await frame.evaluate(() => window.__sendsAll), 0);
    assert.equal(await frame.isHidden('#pad-panel'), true);
    await saveScreenshot(page, 'experimenter-monitor');

    // Resumed from the page, the session runs to its end; the monitor and the schedule say so.
    await page.click(`${row} button[data-action=resume]`);
    await waitFor(async () => (await api(baseUrl, 'GET', `/api/study-sessions/${studySessionId}`)).json.state === 'completed', TEST_HANG_MS, 'the study session to complete');
    await page.waitForSelector('#monitor-state[data-state=completed]');
    assert.equal(await text('#monitor-progress'), `${TRIALS} of ${TRIALS} trials (100%)`);
    assert.equal(operator.seen.readies, 1, 'the operator said ready once');
    await operator.close();
    await page.waitForSelector(`${row}[data-state=completed]`);
    assert.deepEqual(await enabled(), { start: false, pause: false, resume: false, abort: false, cancel: false });
    // The live view goes with the run.
    assert.equal(await text('#monitor-view-note'), 'the study session is completed: no live view');
    assert.equal(await page.$('#monitor-frame'), null);
    // Its live session is ended (by the server, or from the monitor, asked first): the agent is free for the next subject.
    await endLiveSession(started.session_id);
  }));

  test('the trial table shows each trial with its outcome, and the plot the subject\'s catch rate', () => withLogs(async () => {
    requireSetup();
    const trials = (await api(baseUrl, 'GET', `/api/studies/${studyId}/trials`)).json.trials;
    assert.equal(trials.length, TRIALS);
    await page.waitForFunction((n) => document.querySelectorAll('#trials-table tr[data-state=completed]').length === n, TRIALS);
    for (const t of trials) {
      const r = `#trials-table tr[data-trial-id="${t.id}"]`;
      assert.equal(await text(`${r} td:nth-child(2)`), 'P01');
      assert.equal(await text(`${r} td:nth-child(4)`), 'automatic');
      assert.equal(await text(`${r} td.outcome`), `${t.outcome.caught ? 'caught' : 'missed'}, closest ${(100 * t.outcome.closest_m).toFixed(1)} cm`);
      assert.equal(await text(`${r} td:nth-child(12)`), `${((t.ended_at_ns - t.started_at_ns) / 1e9).toFixed(2)} s`);
      assert.equal(await page.getAttribute(`${r} a.replay-link`, 'href'), `/?replay=${t.id}`);
    }
    const caught = trials.filter((t) => t.outcome.caught).length;
    const bar = await page.waitForSelector('[data-plot=rates] rect.bar[data-group=P01][data-key=automatic]');
    assert.equal(await bar.getAttribute('data-attempts'), String(TRIALS));
    assert.equal(await bar.getAttribute('data-successes'), String(caught));
    assert.equal(Number(await bar.getAttribute('data-rate')), Number((caught / TRIALS).toFixed(4)));
    const counts = await page.$$eval('[data-plot=rates] text.count', (els) => els.map((e) => e.textContent));
    assert.deepEqual(counts, [`${caught}/${TRIALS}`, `${caught}/${TRIALS}`], 'the subject and all subjects');
    assert.equal(await text('[data-plot=rates] figcaption'), `catch rate: automatic ${caught} of ${TRIALS} (${Math.round((100 * caught) / TRIALS)}%)`);
    assert.match(await text('[data-plot=detection]'), /no intent-detection data yet$/);
    // The intent analyses have no reach to analyse: nobody sent arm targets (the automatic catcher caught),
    // and they say so; their catch table counts the throws all the same.
    await page.waitForSelector('[data-plot=analysis-counts]');
    assert.match(await text('[data-plot=analysis-counts]'),
      new RegExp(`^intent analyses: 0 of ${TRIALS} trials analysed; skipped: ${TRIALS} × 0 usable operator targets in the trial, at least 10 needed`));
    assert.match(await text('[data-plot=inaccuracy]'), /^Fig\. 4\.20: .*: no analysed trial has a relative inaccuracy/);
    assert.match(await text('[data-plot=table-4-1]'), /^Table 4\.1: no first MJ yet/);
    const all = '[data-plot=catch-table] tr[data-subject=all] td[data-system=automatic]';
    assert.equal(await page.getAttribute(all, 'data-caught'), String(caught));
    assert.equal(await page.getAttribute(all, 'data-throws'), String(TRIALS));

    // Once the outcomes carry the detection's remaining distance, the curve of Fig. 4.19 is drawn from them.
    const [a, b, c] = trials;
    execFileSync('sqlite3', [dbPath, `UPDATE trials SET outcome = json_set(outcome, '$.detection_remaining_m', 1.25) WHERE id = ${a.id};
      UPDATE trials SET outcome = json_set(outcome, '$.detection_remaining_m', 0.5) WHERE id = ${b.id};
      UPDATE trials SET outcome = json_set(outcome, '$.detection_remaining_m', 0.5) WHERE id = ${c.id};`]);
    await page.reload();
    const detection = await page.waitForSelector('[data-plot=detection] path.curve[data-key=automatic]');
    // At or above 0.5 m: all three; at or above 1.25 m: one in three.
    assert.deepEqual(JSON.parse(await detection.getAttribute('data-steps')), [[0.5, 1], [1.25, 0.3333]]);
    await page.locator('#plots-section').scrollIntoViewIfNeeded();
    await saveScreenshot(page, 'experimenter-plots');

    // A completed trial that missed is shown as a miss, not as a success.
    execFileSync('sqlite3', [dbPath, `UPDATE trials SET outcome = json_set(outcome, '$.caught', json('false'), '$.closest_m', 0.231) WHERE id = ${c.id};
      UPDATE trials SET outcome = json_set(outcome, '$.caught', json('true')) WHERE id = ${a.id};`]);
    await page.reload();
    const missed = `#trials-table tr[data-trial-id="${c.id}"] td.state`;
    const caughtCell = `#trials-table tr[data-trial-id="${a.id}"] td.state`;
    await page.waitForSelector(`${missed}[data-result=missed]`);
    assert.equal(await text(missed), 'completed · missed');
    assert.equal(await text(`#trials-table tr[data-trial-id="${c.id}"] td.outcome`), 'missed, closest 23.1 cm');
    assert.equal(await text(caughtCell), 'completed · caught');
    const colours = await page.evaluate(([m, k]) => [m, k].map((sel) => getComputedStyle(document.querySelector(sel)).color), [missed, caughtCell]);
    assert.deepEqual(colours, ['rgb(255, 90, 90)', 'rgb(61, 220, 132)'], 'a miss in the bad colour, a catch in the good one');
  }));

  test('redo is offered where the server allows it; its refusal or the new trial is shown in the trial\'s row', () => withLogs(async () => {
    requireSetup();
    const listed = (await api(baseUrl, 'GET', `/api/studies/${studyId}/trials`)).json.trials;
    // The session is completed: the server redoes none of its trials, and the page offers none, saying why.
    for (const t of listed) {
      assert.equal(t.redo_allowed, false);
      assert.equal(t.redo_refusal, `study session ${studySessionId} is completed: a trial can be redone only while its session is running or paused`);
      const b = `#trials-table tr[data-trial-id="${t.id}"] button[data-action=redo]`;
      assert.equal(await page.isDisabled(b), true, `trial ${t.id}'s redo`);
      assert.equal(await page.getAttribute(b, 'title'), t.redo_refusal);
    }
    // Where the server says it would (played here), the button is on.
    const [first] = listed;
    await page.route('**/api/studies/*/trials', async (route) => {
      const real = await (await route.fetch()).json();
      for (const t of real.trials) if (t.id === first.id) Object.assign(t, { redo_allowed: true, redo_refusal: null });
      return route.fulfill(json(200, real));
    });
    await page.reload();
    await page.waitForSelector(`#trials-table tr[data-trial-id="${first.id}"] button[data-action=redo]:not([disabled])`);
    let answer = json(409, { error: `trial ${first.id} belongs to a completed study session: it cannot be redone` });
    const asked = [];
    await page.route('**/api/trials/*/redo', (route) => {
      asked.push([route.request().method(), new URL(route.request().url()).pathname, route.request().headers().authorization]);
      return route.fulfill(answer);
    });
    const button = `#trials-table tr[data-trial-id="${first.id}"] button[data-action=redo]`;
    await page.click(button);
    const refusal = `#trials-table tr[data-trial-id="${first.id}"] .action-error`;
    await page.waitForSelector(refusal);
    assert.equal(await text(refusal), `redo trial ${first.id}: trial ${first.id} belongs to a completed study session: it cannot be redone`);
    assert.equal(await page.isHidden('#notice'), true, 'not in the banner at the top');
    assert.equal(await page.$$eval('.action-error', (els) => els.length), 1);
    // The next action clears it, and says what it did in the same row.
    answer = json(201, { trial: { ...first, id: first.id + 100, state: 'pending', redo_of: first.id, outcome: null }, redone: { ...first, state: 'redone' } });
    await page.click(button);
    const said = `#trials-table tr[data-trial-id="${first.id}"] .action-info`;
    await page.waitForSelector(said);
    assert.equal(await text(said), `trial ${first.id} will be run again as trial ${first.id + 100}`);
    assert.equal(await page.$$eval('.action-error', (els) => els.length), 0);
    assert.deepEqual(asked, [['POST', `/api/trials/${first.id}/redo`, `Bearer ${TOKEN}`], ['POST', `/api/trials/${first.id}/redo`, `Bearer ${TOKEN}`]]);
    await page.unroute('**/api/trials/*/redo');
    await page.unroute('**/api/studies/*/trials');
  }));

  test('exports a study in one click: progress rows done of rows total, then the download with the token', () => withLogs(async () => {
    requireSetup();
    const requests = [];
    let polls = 0;
    // The export stays at 3 of 12 rows until the test has seen the bar there.
    let job = { state: 'running', rows_done: 3, rows_total: 12, bytes: 300, error: null };
    await page.route('**/api/exports**', (route) => {
      const req = route.request();
      const where = new URL(req.url()).pathname;
      requests.push([req.method(), where, req.headers().authorization, req.postData()]);
      if (req.method() === 'POST' && where === '/api/exports') {
        return route.fulfill(json(202, { id: 7, state: 'running', url: '/api/exports/7', file: '/api/exports/7/file' }));
      }
      if (where === '/api/exports/7') {
        polls += 1;
        return route.fulfill(json(200, job));
      }
      if (where === '/api/exports/7/file') {
        return route.fulfill({ status: 200, contentType: 'application/zip', headers: { 'content-disposition': `attachment; filename="leadtime-study-${studyId}.zip"` }, body: 'PK-fake-zip' });
      }
      return route.fulfill(json(404, { error: 'no such export' }));
    });
    const control = `#protocol-section .export[data-export-scope=study][data-export-id="${studyId}"]`;
    const downloaded = page.waitForEvent('download');
    await page.click(`${control} button[data-export-format=csv]`);
    await page.waitForSelector(`${control} progress[data-rows-done="3"]`);
    const bar = await page.evaluate((sel) => {
      const p = document.querySelector(`${sel} progress`);
      return { value: p.value, max: p.max, text: p.parentElement.textContent.trim() };
    }, control);
    assert.deepEqual(bar, { value: 3, max: 12, text: '3 of 12 rows' });
    const pollsRunning = polls;
    job = { state: 'done', rows_done: 12, rows_total: 12, bytes: 2048, error: null };
    // The file comes without a second click; a link fetches it again.
    const download = await downloaded;
    await page.waitForSelector(`${control} a.export-download`);
    assert.equal(await text(`${control} .export-status`), '12 rows, 2048 bytes download again');
    assert.equal(download.suggestedFilename(), `leadtime-study-${studyId}.zip`, 'the name the server gave it');
    assert.equal(fs.readFileSync(await download.path(), 'utf8'), 'PK-fake-zip');
    assert.deepEqual(requests[0], ['POST', '/api/exports', `Bearer ${TOKEN}`, JSON.stringify({ scope: 'study', id: studyId, format: 'csv' })]);
    assert.equal(polls, pollsRunning + 1, 'polling stops once done');
    assert.deepEqual(requests.at(-1).slice(0, 3), ['GET', '/api/exports/7/file', `Bearer ${TOKEN}`]);
    // Study sessions and trials have theirs, in JSON lines too.
    assert.ok(await page.$(`.export[data-export-scope=study_session][data-export-id="${studySessionId}"] button[data-export-format=jsonl]`));
    const trialExports = await page.$$('#trials-table .export[data-export-scope=trial]');
    assert.equal(trialExports.length, TRIALS);
    await page.unroute('**/api/exports**');
    assert.equal(requests.filter(([m, w]) => m === 'GET' && w === '/api/exports/7/file').length, 1, 'one file fetched');
    await saveScreenshot(page, 'experimenter-study');
  }));

  let second; // the second subject's study session
  test('the second subject: a refused start is said in its row and cleared by the next; abort asks first, with a reason', { timeout: TEST_HANG_MS }, () => withLogs(async () => {
    requireSetup();
    const p02 = (await api(baseUrl, 'POST', `/api/studies/${studyId}/subjects`, consentedSubject('P02', { age: 31, identity: { full_name: 'Bo Example' } }))).json;
    await page.reload();
    await page.waitForSelector(`#schedule-form [data-field=subject_id] option[value="${p02.id}"]`, { state: 'attached' });
    await page.selectOption('#schedule-form [data-field=subject_id]', String(p02.id));
    await page.click('#schedule-form button[type=submit]');
    await page.waitForSelector('#schedule-result');
    second = (await api(baseUrl, 'GET', `/api/studies/${studyId}/sessions`)).json.sessions.find((x) => x.subject_id === p02.id);
    const row = `#sessions-table tr[data-study-session-id="${second.id}"]`;
    // A start the server refuses (played): its word in the row, not at the top of the page.
    await page.route(`**/api/study-sessions/${second.id}/start`, (route) => route.fulfill(json(409, { error: 'the agent is driven by another session' })));
    await page.click(`${row} button[data-action=start]`);
    await page.waitForSelector(`${row} .action-error`);
    assert.equal(await text(`${row} .action-error`), `start study session ${second.id}: the agent is driven by another session`);
    assert.equal(await page.$eval(`${row} .action-error`, (el) => el.closest('tr').dataset.studySessionId), String(second.id));
    assert.equal(await page.isHidden('#notice'), true);
    const apart = await page.$eval(row, (tr) => Math.abs(tr.querySelector('.action-error').getBoundingClientRect().y - tr.querySelector('button[data-action=start]').getBoundingClientRect().y));
    assert.ok(apart < 80, `the refusal is ${apart} px from its button`);
    await page.unroute(`**/api/study-sessions/${second.id}/start`);
    // Started again: the refusal goes; the second subject starts after the first.
    await page.click(`${row} button[data-action=start]`);
    await page.waitForSelector(`${row}[data-state=running]`);
    await page.click(`${row} button[data-action=pause]`);
    await page.waitForSelector(`${row}[data-state=paused]`);
    assert.equal(await page.$$eval('.action-error', (els) => els.length), 0, 'cleared by the next action');
    second = (await api(baseUrl, 'GET', `/api/study-sessions/${second.id}`)).json;
    assert.ok(Number.isInteger(second.session_id));
    await page.waitForSelector('#monitor-console-link');
    // Abort asks first: nothing is aborted until the yes, and the reason is kept as a note.
    await page.click(`${row} button[data-action=abort]`);
    await page.waitForSelector(`tr[data-abort-of="${second.id}"]`);
    assert.equal((await api(baseUrl, 'GET', `/api/study-sessions/${second.id}`)).json.state, 'paused');
    await page.click(`tr[data-abort-of="${second.id}"] button[data-action=keep]`);
    await page.waitForSelector(`tr[data-abort-of="${second.id}"]`, { state: 'detached' });
    assert.equal((await api(baseUrl, 'GET', `/api/study-sessions/${second.id}`)).json.state, 'paused');
    await page.click(`${row} button[data-action=abort]`);
    await page.fill(`tr[data-abort-of="${second.id}"] input`, 'the subject felt unwell');
    await page.click(`tr[data-abort-of="${second.id}"] button[data-action=confirm-abort]`);
    await page.waitForSelector(`${row}[data-state=aborted]`);
    const notes = (await api(baseUrl, 'GET', `/api/study-sessions/${second.id}/notes`)).json.notes;
    assert.deepEqual(notes.filter((n) => n.text.startsWith('aborted')).map((n) => n.text), ['aborted: the subject felt unwell']);
    // Its live session ended too, so the next subject can start at once.
    await endLiveSession(second.session_id);
  }));

  test('another tab re-issues the join link, and shows the notes\' times in the experimenter\'s time zone', { timeout: TEST_HANG_MS }, () => withLogs(async () => {
    requireSetup();
    // The first subject's session: a note, read in New York (UTC−5 in December).
    const note = (await api(baseUrl, 'POST', `/api/study-sessions/${studySessionId}/notes`, { text: 'time check' })).json;
    const tab = await newPage({ viewport: { width: 1280, height: 900 }, label: 'second tab', timezoneId: 'America/New_York' });
    await tab.goto(`${baseUrl}/experimenter.html?token=${TOKEN}#study=${studyId}&monitor=${second.id}`);
    await tab.waitForSelector(`#sessions-table tr[data-study-session-id="${studySessionId}"]`);
    await tab.click(`#sessions-table tr[data-study-session-id="${studySessionId}"] button[data-action=notes]`);
    const shown = await tab.waitForSelector(`tr[data-notes-of="${studySessionId}"] li[data-note-id="${note.id}"] time`);
    const [day, clock] = (await shown.textContent()).trim().split(' ');
    const offsetMin = (Date.parse(`${day}T${clock}Z`) - Math.floor(Date.parse(note.written_at) / 1000) * 1000) / 60000;
    assert.equal(offsetMin, -300, `${await shown.textContent()} for ${note.written_at}`);
    assert.equal(await shown.getAttribute('datetime'), note.written_at);
    // The trial table's start times likewise.
    const [t1] = (await api(baseUrl, 'GET', `/api/studies/${studyId}/trials`)).json.trials;
    const started = (await tab.textContent(`#trials-table tr[data-trial-id="${t1.id}"] td.time`)).trim();
    const utcHour = new Date(t1.started_at_ns / 1e6).getUTCHours();
    assert.equal(Number(started.slice(0, 2)), (utcHour + 24 - 5) % 24, `started ${started}`);
    await tab.close();

    // A tab that was not told a live session's join link reads it from the server, and can re-issue it (the old revoked).
    const other = await newPage({ viewport: { width: 1280, height: 900 }, label: 'third tab' });
    const third = (await api(baseUrl, 'POST', '/api/sessions', { name: 'join link check' })).json;
    const asked = [];
    other.on('request', (r) => {
      if (/\/join-link$/.test(new URL(r.url()).pathname)) asked.push([r.method(), new URL(r.url()).pathname, r.headers().authorization]);
    });
    // The study session's record pointing at that live session (played): the monitor of a running one.
    await other.route(`**/api/study-sessions/${second.id}`, async (route) => {
      const real = await (await route.fetch()).json();
      return route.fulfill(json(200, { ...real, state: 'running', session_id: third.id }));
    });
    await other.goto(`${baseUrl}/experimenter.html?token=${TOKEN}#study=${studyId}&monitor=${second.id}`);
    await other.waitForSelector('#monitor-console-link');
    assert.equal(await other.getAttribute('#monitor-console-link', 'href'), third.join_url);
    await other.click('#renew-join-link');
    await other.waitForFunction((old) => {
      const a = document.querySelector('#monitor-console-link');
      return a && a.getAttribute('href') !== old;
    }, third.join_url);
    const fresh = (await api(baseUrl, 'GET', `/api/sessions/${third.id}/join-link`)).json.join_url;
    assert.notEqual(fresh, third.join_url);
    assert.equal(await other.getAttribute('#monitor-console-link', 'href'), fresh);
    assert.equal(await other.getAttribute('#copy-join-link', 'data-copy'), `${baseUrl}${fresh}`);
    assert.equal((await other.textContent('#monitor-join .action-info')).trim(), 'a new join link: the old one no longer admits');
    assert.deepEqual(asked.slice(0, 2), [['GET', `/api/sessions/${third.id}/join-link`, `Bearer ${TOKEN}`],
      ['POST', `/api/sessions/${third.id}/join-link`, `Bearer ${TOKEN}`]]);
    await other.close();
    assert.equal((await api(baseUrl, 'DELETE', `/api/sessions/${third.id}`)).status, 200);
  }));

  test('the pages fit 1024 × 640 without sideways scrolling, and no button sticks out of its card at 1440', { timeout: TEST_HANG_MS }, () => withLogs(async () => {
    requireSetup();
    const small = await newPage({ viewport: { width: 1024, height: 640 }, label: '1024 × 640' });
    await small.goto(`${baseUrl}/experimenter.html?token=${TOKEN}#study=${studyId}&monitor=${studySessionId}`);
    await small.waitForSelector('#trials-table');
    await small.waitForSelector('#monitor-progress');
    const widths = (p) => p.evaluate(() => ({ scroll: document.scrollingElement.scrollWidth, client: document.documentElement.clientWidth }));
    const sticking = (p) => p.evaluate(() => [...document.querySelectorAll('button')].filter((b) => b.offsetParent !== null).map((b) => {
      const r = b.getBoundingClientRect();
      const card = (b.closest('.card') ?? document.body).getBoundingClientRect();
      return { label: b.textContent, out: Math.max(r.right - card.right, card.left - r.left) };
    }).filter((b) => b.out > 0.5));
    const at1024 = await widths(small);
    assert.ok(at1024.scroll <= 1024, `the page is ${at1024.scroll} px wide at 1024`);
    assert.deepEqual(await sticking(small), []);
    await saveScreenshot(small, 'experimenter-1024-study');
    await small.evaluate(() => document.getElementById('schedule-section').scrollIntoView());
    await saveScreenshot(small, 'experimenter-1024-schedule');
    await small.evaluate(() => document.getElementById('monitor-section').scrollIntoView());
    await saveScreenshot(small, 'experimenter-1024-monitor');
    await small.evaluate(() => document.getElementById('trials-section').scrollIntoView());
    await saveScreenshot(small, 'experimenter-1024-trials');
    console.log(`page width at 1024 × 640: ${at1024.scroll} px`);
    await small.setViewportSize({ width: 1440, height: 900 });
    await small.waitForFunction(() => document.documentElement.clientWidth > 1400);
    const at1440 = await widths(small);
    assert.ok(at1440.scroll <= 1440, `the page is ${at1440.scroll} px wide at 1440`);
    assert.deepEqual(await sticking(small), []);
    await small.close();
    // The refusals the tests asked for (the bad age, the tokens, the redo, the start) are the only errors the pages logged.
    assert.deepEqual(errors.filter((e) => !/status of (400|401|403|409)/.test(e)), []);
  }));
});
