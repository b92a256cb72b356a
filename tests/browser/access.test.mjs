// Access in the experimenter pages, in Chromium at 1024×640 against the real
// server and the simulated catching site (docs/access.md): the experimenter
// makes an observer token (shown once, with its link and copy buttons), the
// observer opens the link and reads the study without being able to write,
// the experimenter revokes it and the observer's page is refused saying so;
// the monitor of a running study session makes the session's watch link,
// shows it to copy, embeds the console with it, and revokes it; a trial's
// replay opens in a tab that starts with the pages' token.
//
// Run from tests/: node --test browser/access.test.mjs

import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { describe, test } from 'node:test';
import { browserFixture, saveScreenshot } from '../lib/console_page.mjs';
import { api, repoRoot, waitFor } from '../lib/stack.mjs';
import { openReadyOperator } from '../lib/ready_operator.mjs';
import { consentedSubject } from '../lib/subjects.mjs';

const VIEWPORT = { width: 1024, height: 640 };
const TRIALS = 2;
const template = {
  format: 'leadtime-protocol 1', name: 'access-auto', title: 'Automatic catching, two throws', task: 'catching',
  launcher_pattern: 'shared/data/throw-patterns/catching-window.throws', counterbalance: false, virtual_delay_ms: 100,
  conditions: [{ system: 'automatic', practice_trials: 0, recorded_sets: 1, trials_per_set: TRIALS, pause_s: 0 }],
};

describe('access in the experimenter pages', { timeout: 120000 }, () => {
  let stack;
  let page;
  let study;
  let subject;
  const { withLogs, requireSetup, newPage } = browserFixture(async (f) => {
    const protocols = f.tempDir();
    fs.writeFileSync(path.join(protocols, 'access-auto.json'), JSON.stringify(template));
    const map = path.join(repoRoot, 'shared', 'data', 'maps', 'catching.map');
    stack = await f.startStack({ agentArgs: ['--map', map], serverArgs: ['--map', map, '--protocols', protocols] });
    study = (await api(stack.baseUrl, 'POST', '/api/studies', { name: 'access study', protocol: 'access-auto' })).json;
    subject = (await api(stack.baseUrl, 'POST', `/api/studies/${study.id}/subjects`, consentedSubject('A01', { age: 37 }))).json;
    page = await f.newPage({ viewport: VIEWPORT, label: 'experimenter' });
  });

  const text = async (p, selector) => (await p.textContent(selector)).trim();

  test('the experimenter makes an observer token; the observer reads with its link; once revoked it is refused', () => withLogs(async () => {
    requireSetup();
    await page.goto(`${stack.baseUrl}/experimenter.html?token=${stack.token}`);
    await page.waitForSelector('#role[data-role=experimenter]');
    await page.waitForSelector('#observer-token-form');
    await page.fill('#observer-token-form [data-field=label]', 'pilot observer');
    await page.selectOption('#observer-token-form [data-field=expires_in_s]', String(7 * 24 * 3600));
    await page.click('#observer-token-form button[type=submit]');
    await page.waitForSelector('#observer-token-made');
    const token = await text(page, '#observer-token-value');
    assert.match(token, /^[0-9a-f]{64}$/);
    const link = `${stack.baseUrl}/experimenter.html?token=${token}`;
    assert.equal(await page.getAttribute('#observer-token-link', 'href'), link);
    assert.equal(await page.getAttribute('#copy-observer-token', 'data-copy'), token);
    assert.equal(await page.getAttribute('#copy-observer-link', 'data-copy'), link);
    const listed = (await api(stack.baseUrl, 'GET', '/api/observer-tokens')).json.observer_tokens;
    assert.equal(listed.length, 1);
    const made = listed[0];
    assert.equal(made.label, 'pilot observer');
    const days = (Date.parse(made.expires_at) - Date.parse(made.created_at)) / 86400e3;
    assert.ok(Math.abs(days - 7) < 1e-6, `it lasts ${days} days`);
    const row = `#observer-tokens-table tr[data-token-id="${made.id}"]`;
    assert.equal(await text(page, `${row} td.state`), 'active');
    await page.locator('#observer-tokens').scrollIntoViewIfNeeded();
    await saveScreenshot(page, 'access-observer-token-made');

    // The observer, in a browser of their own, opens the link: the study reads, nothing writes.
    const observer = await newPage({ viewport: VIEWPORT, label: 'observer' });
    await observer.goto(link);
    await observer.waitForSelector('#role[data-role=observer]');
    assert.equal(new URL(observer.url()).search, '', 'the token left the address bar');
    await observer.waitForSelector(`li[data-study-id="${study.id}"]`);
    await observer.click(`li[data-study-id="${study.id}"] a`);
    await observer.waitForSelector(`#subjects-table tr[data-subject-id="${subject.id}"]`);
    assert.match(await observer.textContent('#subjects-section'), /A01/);
    assert.equal(await observer.getAttribute('#study-form button[type=submit]', 'title'), 'observer: read-only');
    assert.equal(await observer.isDisabled('#study-form button[type=submit]'), true);
    assert.equal(await observer.isHidden('#observer-tokens'), true);
    await saveScreenshot(observer, 'access-observer-reads');

    // Revoked by the experimenter: the observer's next request is refused, and the page says so.
    await page.click(`${row} button[data-action=revoke]`);
    await page.waitForSelector(`${row}[data-state=revoked]`);
    assert.equal(await page.isDisabled(`${row} button[data-action=revoke]`), true);
    assert.equal(await page.$('#observer-token-made'), null, 'the revoked token is no longer shown');
    await observer.reload();
    await observer.waitForSelector('#token-error:not([hidden])');
    assert.equal(await text(observer, '#token-error'), 'token needed: the observer token was revoked');
    assert.equal(await text(observer, '#role'), 'no token');
    await observer.waitForSelector('#needs-token');
    assert.ok(!(await observer.textContent('body')).includes('A01'), 'nothing of the subject shows');
    await saveScreenshot(observer, 'access-observer-revoked');
    await page.reload();
    await page.waitForSelector('#access-refusals');
    assert.match(await text(page, '#access-refusals'), /[1-9]\d* revoked/);
    await observer.close();
  }));

  test('the monitor makes the live session\'s watch link, embeds the console with it and revokes it; a replay opens with the token', () => withLogs(async () => {
    requireSetup();
    const scheduled = (await api(stack.baseUrl, 'POST', `/api/studies/${study.id}/sessions`, { subject_id: subject.id })).json;
    const live = (await api(stack.baseUrl, 'POST', '/api/sessions', { name: 'access live' })).json;
    // An operator who says ready: no trial starts before.
    const operator = await openReadyOperator(stack.wsUrl, live);
    assert.equal((await api(stack.baseUrl, 'POST', `/api/study-sessions/${scheduled.id}/start`, { session_id: live.id })).status, 200);
    // Paused at once: it holds after its first trial, live, while the monitor is looked at.
    assert.equal((await api(stack.baseUrl, 'POST', `/api/study-sessions/${scheduled.id}/pause`)).status, 200);
    await page.goto('about:blank');
    await page.goto(`${stack.baseUrl}/experimenter.html#study=${study.id}&monitor=${scheduled.id}`);
    await page.waitForSelector('#monitor-watch-link');
    const watch = (await api(stack.baseUrl, 'GET', `/api/sessions/${live.id}/watch-link`)).json;
    assert.equal(await page.getAttribute('#monitor-watch-link', 'href'), `${stack.baseUrl}${watch.watch_url}`);
    assert.equal(await page.getAttribute('#copy-watch-link', 'data-copy'), `${stack.baseUrl}${watch.watch_url}`);
    assert.equal(await page.getAttribute('#monitor-frame', 'src'), watch.watch_url);
    const frame = page.frame({ url: /watch=/ });
    await frame.waitForFunction(() => window.leadtime?.statesReceived > 3, null, { timeout: 30000 });
    assert.equal(await frame.evaluate(() => window.leadtime.observing), true);
    // The monitor draws itself again every second: scrolled to by its section, which stays.
    await page.evaluate(() => document.querySelector('#monitor-section').scrollIntoView());
    await saveScreenshot(page, 'access-watch-link');

    // Revoked: the link no longer admits, the monitor says so and offers a new one.
    await page.click('#revoke-watch-link');
    await page.waitForSelector('#renew-watch-link:has-text("make a link")');
    assert.equal((await api(stack.baseUrl, 'GET', `/api/sessions/${live.id}/watch-link`)).json.watch_token, null);
    await page.waitForSelector('#monitor-view-note');
    assert.equal(await text(page, '#monitor-view-note'), 'watching the session live needs its watch link from the experimenter');
    await saveScreenshot(page, 'access-watch-link-revoked');

    // The run ends by itself (the automatic catcher); a trial's replay opens in a tab that has the token.
    assert.equal((await api(stack.baseUrl, 'POST', `/api/study-sessions/${scheduled.id}/resume`, {})).status, 200);
    await waitFor(async () => (await api(stack.baseUrl, 'GET', `/api/study-sessions/${scheduled.id}`)).json.state === 'completed',
      60000, 'the study session to complete', 200);
    await page.waitForSelector('#trials-table tr[data-state=completed] a.replay-link', { timeout: 15000 });
    const [replay] = await Promise.all([page.waitForEvent('popup'), page.click('#trials-table tr[data-state=completed] a.replay-link')]);
    await replay.waitForFunction(() => window.leadtime?.lastState?.replay?.duration_s > 0, null, { timeout: 30000 });
    assert.equal(await replay.evaluate(() => sessionStorage.getItem('leadtime.experimenterToken')), stack.token);
    await replay.close();
    await operator.close();
  }));
});
