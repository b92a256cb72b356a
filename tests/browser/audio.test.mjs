// Browser test of the console's sound: no AudioContext before the operator's
// first gesture, a collision sound when the simulated robot (in the office
// map) drives into a chair, the "go" cue API, and muting with M or the
// checkbox, remembered across a reload. (Whether a loudspeaker makes the
// sound is not observable headless: the test sees the AudioContext's state
// and the cues handed to it.)

import assert from 'node:assert/strict';
import path from 'node:path';
import { describe, test } from 'node:test';
import { browserFixture, statesLater, waitCommandsFlow, waitConnected } from '../lib/console_page.mjs';
import { repoRoot, SUITE_HANG_MS, TEST_HANG_MS } from '../lib/stack.mjs';

const officeMap = path.join(repoRoot, 'shared', 'data', 'maps', 'office.map');

describe('console sound', { timeout: SUITE_HANG_MS }, () => {
  let page;
  const { withLogs, requireSetup, errors } = browserFixture(async (fixture) => {
    const stack = await fixture.startStack({ serverArgs: ['--map', officeMap], agentArgs: ['--map', officeMap] });
    page = await fixture.openConsole(stack.baseUrl);
    await waitCommandsFlow(page);
  });

  const audio = () => page.evaluate(() => window.leadtime.audio);

  test('no AudioContext until a gesture; driving into a chair plays the collision sound once per contact', { timeout: TEST_HANG_MS }, () => withLogs(async () => {
    requireSetup();
    const quiet = await audio();
    assert.equal(quiet.context, 'none', 'an AudioContext was made before any gesture');
    assert.equal(await page.evaluate(() => window.leadtime.playGoCue()), false);
    assert.equal((await audio()).counts.go.unplayable, 1);

    const before = await page.evaluate(() => window.leadtime.lastState.debug_ground_truth.collisions);
    // chair-5 stands about 2.5 m ahead of the start, across the robot's path.
    await page.keyboard.down('ArrowUp');
    try {
      const made = await audio();
      assert.notEqual(made.context, 'none', 'the key press made no AudioContext');
      await page.waitForFunction((n) => window.leadtime.lastState.debug_ground_truth.collisions > n, before);
    } finally {
      await page.keyboard.up('ArrowUp');
    }
    await statesLater(page, 10);
    const { after, sound } = await page.evaluate(() => ({
      after: { collisions: window.leadtime.lastState.debug_ground_truth.collisions, robot: window.leadtime.lastState.robot },
      sound: window.leadtime.audio,
    }));
    console.log(`collisions ${before} -> ${after.collisions} at x ${after.robot.x_m.toFixed(2)} m; AudioContext ${sound.context}; cues ${JSON.stringify(sound.counts.collision)}`);
    assert.equal(sound.context, 'running');
    assert.equal(sound.collisionCues, after.collisions - before, 'one cue per new collision');
    assert.equal(sound.counts.collision.played, after.collisions - before);
    assert.equal(await page.evaluate(() => window.leadtime.playGoCue()), true, 'the go cue did not play');
  }));

  test('M mutes, the HUD says so, and the choice survives a reload; the checkbox unmutes', { timeout: TEST_HANG_MS }, () => withLogs(async () => {
    requireSetup();
    assert.equal((await audio()).muted, false);
    assert.equal((await page.textContent('#mute-label')).trim(), 'sound on');
    await page.keyboard.press('KeyM');
    assert.equal((await audio()).muted, true);
    assert.equal((await page.textContent('#mute-label')).trim(), 'sound muted');
    assert.equal(await page.isChecked('#mute-toggle'), true);
    assert.equal(await page.evaluate(() => localStorage.getItem('leadtime.audio.muted')), 'true');

    await page.reload({ waitUntil: 'load' });
    await waitConnected(page);
    const reloaded = await audio();
    assert.equal(reloaded.muted, true, 'mute forgotten on reload');
    assert.equal(await page.isChecked('#mute-toggle'), true);
    assert.equal((await page.textContent('#mute-label')).trim(), 'sound muted');
    await page.keyboard.press('ArrowDown'); // a gesture: the context exists, the cue is still silent
    assert.equal(await page.evaluate(() => window.leadtime.playGoCue()), false);
    assert.equal((await audio()).counts.go.muted, 1);

    await page.click('#mute-toggle');
    assert.equal((await audio()).muted, false);
    assert.equal(await page.evaluate(() => localStorage.getItem('leadtime.audio.muted')), 'false');
    assert.equal(await page.evaluate(() => window.leadtime.playGoCue()), true);
  }));

  test('shows no errors', () => {
    requireSetup();
    assert.deepEqual(errors, []);
  });
});
