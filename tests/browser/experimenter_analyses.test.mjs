// The experimenter page's intent-analysis plots in Chromium, over a real
// catching study: the server and the simulated agent run one subject's
// session of system A while a scripted operator reaches for each throw
// (tests/lib/reaching_operator.mjs). The page must draw Table 4.1, the
// catch table, the K and R (Fig. 4.20) distributions and Figs. 4.14, 4.16,
// 4.17 and 4.18 with the counts GET /api/studies/{id}/analyses gives, and
// those counts must be the recording's. A study of two interfaces offers
// the analyses of each.
//
// Run from tests/: node --test --test-concurrency=1 browser/experimenter_analyses.test.mjs

import assert from 'node:assert/strict';
import path from 'node:path';
import { describe, test } from 'node:test';
import { browserFixture, saveScreenshot } from '../lib/console_page.mjs';
import { reachingProtocol, runReachingSession } from '../lib/reaching_operator.mjs';
import { api, repoRoot, SUITE_HANG_MS } from '../lib/stack.mjs';
import { consentedSubject } from '../lib/subjects.mjs';
import { query } from '../lib/sqlite.mjs';

const TRIALS = 4;

describe('the experimenter page draws the intent analyses', { timeout: SUITE_HANG_MS }, () => {
  let page;
  let stack;
  let studyId;
  const { withLogs, requireSetup } = browserFixture(async (f) => {
    const map = path.join(repoRoot, 'shared', 'data', 'maps', 'catching.map');
    stack = await f.startStack({ agentArgs: ['--map', map], serverArgs: ['--map', map] });
    const study = (await api(stack.baseUrl, 'POST', '/api/studies', { name: 'plotted reaches', protocol_definition: reachingProtocol(TRIALS) })).json;
    studyId = study.id;
    const subject = (await api(stack.baseUrl, 'POST', `/api/studies/${study.id}/subjects`, consentedSubject('P7'))).json;
    const studySession = (await api(stack.baseUrl, 'POST', `/api/studies/${study.id}/sessions`, { subject_id: subject.id })).json;
    await runReachingSession(stack, studySession.id);
    page = await f.newPage({ viewport: { width: 1280, height: 1400 }, label: 'analyses' });
  }, { setupTimeout: 90000 });

  const attr = (selector, name) => page.getAttribute(selector, name);

  test('every figure with the route\'s counts, the counts the recording\'s', () => withLogs(async () => {
    requireSetup();
    const a = (await api(stack.baseUrl, 'GET', `/api/studies/${studyId}/analyses`)).json;
    const recorded = query(stack.dbPath, `SELECT t.outcome FROM trials t JOIN blocks b ON b.id = t.block_id JOIN study_sessions ss
      ON ss.id = b.study_session_id WHERE ss.study_id = ${studyId} AND t.recorded = 1 AND t.state = 'completed'`);
    assert.equal(a.counts.trials, recorded.length);
    assert.ok(a.counts.analysed >= 2, JSON.stringify(a.counts));
    const caught = recorded.filter((t) => JSON.parse(t.outcome).caught).length;

    // The study data need a token: the page takes the experimenter's from its link.
    await page.goto(`${stack.baseUrl}/experimenter.html?token=${stack.token}#study=${studyId}`);
    await page.waitForSelector('[data-plot=analysis-counts]');
    assert.equal(await attr('[data-plot=analysis-counts]', 'data-analysed'), String(a.counts.analysed));
    assert.match(await page.textContent('[data-plot=analysis-counts]'), new RegExp(`${a.counts.analysed} of ${recorded.length} trials analysed`));

    // Table 4.1: the subject's row and the total, n the trials with a first MJ.
    const withFirst = a.trials.filter((t) => t.first_mj).length;
    assert.equal(await attr('[data-plot=table-4-1] tr[data-subject=P7]', 'data-n'), String(withFirst));
    assert.equal(await attr('[data-plot=table-4-1] tr[data-subject=all]', 'data-n'), String(withFirst));
    const duration = a.table_4_1[0].first_mj_duration_s;
    assert.match(await page.textContent('[data-plot=table-4-1] tr[data-subject=P7] td:nth-child(3)'), new RegExp(`^${duration.mean.toFixed(3)} ± `));

    // Tables 4.2–4.3: the throws and catches of the recorded trials.
    for (const row of ['P7', 'all']) {
      const cell = `[data-plot=catch-table] tr[data-subject=${row}] td[data-system=A]`;
      assert.equal(await attr(cell, 'data-caught'), String(caught));
      assert.equal(await attr(cell, 'data-throws'), String(recorded.length));
    }

    // K and R: one curve for system A, over the trials that have each.
    const ks = a.trials.filter((t) => typeof t.k_peak?.k === 'number').length;
    const rs = a.trials.filter((t) => typeof t.relative_inaccuracy === 'number').length;
    assert.ok(rs >= 2);
    assert.equal(await attr('[data-plot=inaccuracy] path.curve[data-key=A]', 'data-n'), String(rs));
    const steps = JSON.parse(await attr('[data-plot=inaccuracy] path.curve[data-key=A]', 'data-steps'));
    const sortedR = a.trials.map((t) => t.relative_inaccuracy).filter((r) => typeof r === 'number').sort((x, y) => x - y);
    assert.deepEqual(steps.map((s) => s[0]), [...new Set(sortedR)]);
    assert.equal(steps.at(-1)[1], 1);
    if (ks > 0) assert.equal(await attr('[data-plot=k] path.curve[data-key=A]', 'data-n'), String(ks));
    else assert.match(await page.textContent('[data-plot=k]'), /no analysed trial has a prediction at a speed peak/);

    // Fig. 4.14: prediction and hand, over the trials the hand left the radius in.
    const fig14 = await page.$$eval('[data-plot=fig-4-14] path.curve', (els) => els.map((e) => [e.dataset.key, e.dataset.n]));
    const n14 = Math.max(...a.fig_4_14.points.map((p) => p.trials));
    assert.deepEqual(fig14, [['prediction', String(n14)], ['hand (no prediction)', String(n14)]]);
    assert.equal(await attr('[data-plot=fig-4-14]', 'data-gain-n'), String(a.fig_4_14.time_gain.n));
    // Fig. 4.15: the medians of the same trials, drawn point for point.
    const fig15 = await page.$$eval('[data-plot=fig-4-15] path.curve', (els) => els.map((e) => [e.dataset.key, e.dataset.n]));
    assert.deepEqual(fig15, [['prediction', String(n14)], ['hand (no prediction)', String(n14)]]);
    const medians = JSON.parse(await attr('[data-plot=fig-4-15] path.curve[data-key=prediction]', 'data-points'));
    assert.deepEqual(medians, a.fig_4_15.points.filter((p) => p.trials > 0).map((p) => [p.before_impact_s, p.median_predicted_m]));
    const p200 = a.fig_4_15.points[40];  // 5 ms steps
    assert.equal(p200.before_impact_s, 0.2);
    const caption15 = await page.textContent('[data-plot=fig-4-15] figcaption');
    if (p200.trials > 0) {
      assert.match(caption15, new RegExp(`200 ms before impact: prediction ${Math.round(p200.median_predicted_m * 100)} cm, hand ${Math.round(p200.median_hand_m * 100)} cm`));
    } else {
      assert.doesNotMatch(caption15, /200 ms before impact/);
    }
    // Fig. 4.16: four times before impact, each over the analysed trials.
    const fig16 = await page.$$eval('[data-plot=fig-4-16] path.curve', (els) => els.map((e) => [e.dataset.key, e.dataset.n, JSON.parse(e.dataset.points).length]));
    assert.deepEqual(fig16, [0, 100, 200, 300].map((ms) => [`${ms} ms before impact`, String(a.counts.analysed), 30]));
    // Figs. 4.17 (the subject) and 4.18 (four models).
    assert.equal(await page.$$eval('[data-plot=fig-4-17] path.curve', (els) => els.map((e) => e.dataset.key).join()), 'P7');
    assert.deepEqual(await page.$$eval('[data-plot=fig-4-18] path.curve', (els) => els.map((e) => e.dataset.key)),
      ['MJ', 'zeroth order', 'first order', 'second order']);
    const zeroth = JSON.parse(await attr('[data-plot=fig-4-18] path.curve[data-key="zeroth order"]', 'data-points'));
    const all = a.fig_4_18.find((s) => s.system === null);
    assert.deepEqual(zeroth, all.points.map((p) => [p.alpha, p.zeroth_m]));
    await page.locator('#plots-section').scrollIntoViewIfNeeded();
    await saveScreenshot(page, 'experimenter-analyses');
  }));

  test('practice trials join when the toggle is off, and the analyses are asked again', () => withLogs(async () => {
    requireSetup();
    const asked = [];
    page.on('request', (r) => { if (r.url().includes('/analyses')) asked.push(new URL(r.url()).search); });
    await page.uncheck('#plots-section label.toggle input');
    await page.waitForFunction((n) => document.querySelector('[data-plot=analysis-counts]')?.textContent.includes(`of ${n} trials analysed`), TRIALS);
    assert.deepEqual(asked, ['?recorded=false']);
    assert.equal(await page.locator('#analyses-interface').count(), 0, 'a study of one interface offers no choice of interface');
  }));

  test('a study of two interfaces offers the analyses of each (Table 4.1 (a) and (b))', () => withLogs(async () => {
    requireSetup();
    const protocol = reachingProtocol(TRIALS);
    protocol.name = 'reaching-two';
    protocol.conditions = [{ ...protocol.conditions[0], interface: 'display' }, { ...protocol.conditions[0], interface: 'xr' }];
    const two = (await api(stack.baseUrl, 'POST', '/api/studies', { name: 'two interfaces', protocol_definition: protocol })).json;
    const subject = (await api(stack.baseUrl, 'POST', `/api/studies/${two.id}/subjects`, consentedSubject('Q1'))).json;
    assert.equal((await api(stack.baseUrl, 'POST', `/api/studies/${two.id}/sessions`, { subject_id: subject.id })).status, 201);
    const asked = [];
    page.on('request', (r) => { if (r.url().includes(`/studies/${two.id}/analyses`)) asked.push(new URL(r.url()).search); });
    await page.goto('about:blank');  // a new hash alone would not load the page again
    await page.goto(`${stack.baseUrl}/experimenter.html#study=${two.id}`);
    await page.waitForSelector('[data-plot=analysis-counts]');
    assert.deepEqual(await page.$$eval('#analyses-interface option', (os) => os.map((o) => [o.value, o.textContent])),
      [['', 'all'], ['display', 'display'], ['xr', 'xr']]);
    await page.selectOption('#analyses-interface', 'xr');
    await page.waitForSelector('#analyses[data-interface=xr]');
    assert.deepEqual(asked, ['?recorded=true', '?recorded=true&interface=xr']);
    assert.equal(await page.inputValue('#analyses-interface'), 'xr');
    assert.match(await page.textContent('[data-plot=analysis-counts]'), /0 of 0 trials analysed/);
  }));
});
