// leadtime-subject, the SIMULATED operator, as a user of it runs it: handed
// the operator console link the experimenter pages show (--join-url), it
// joins as the operator; asked for N throws, it stops after exactly N
// outcomes even when the site throws faster than it brings the can home.

import assert from 'node:assert/strict';
import path from 'node:path';
import { after, before, describe, test } from 'node:test';
import { api, buildDir, HANG_MS, repoRoot, startStack, waitFor } from '../lib/stack.mjs';
import { ChildProcess, requireExecutable } from '../lib/processes.mjs';

const catchingMap = path.join(repoRoot, 'shared', 'data', 'maps', 'catching.map');
const subjectBinary = path.join(buildDir, 'tests', 'subject', 'leadtime-subject');

function finalLine(subject) {
  const line = subject.stdout.trim().split('\n').at(-1);
  return JSON.parse(line);
}

async function exitOf(subject) {
  const exit = await Promise.race([subject.exited, new Promise((r) => setTimeout(() => r(null), HANG_MS).unref())]);
  assert.ok(exit, `the subject stops\n${subject.report()}`);
  return exit;
}

describe('leadtime-subject (server + simulated catching site + simulated operator)', () => {
  let stack;
  const subjects = [];

  before(async () => {
    requireExecutable(subjectBinary, 'leadtime-subject');
    stack = await startStack({ agentArgs: ['--map', catchingMap], serverArgs: ['--map', catchingMap] });
  });

  after(async () => {
    for (const s of subjects) if (!s.exit) await s.stop();
    await stack?.stop();
  });

  const spawnSubject = (args) => {
    const s = new ChildProcess('subject', subjectBinary, args);
    subjects.push(s);
    return s;
  };

  test('joins from the operator console link and stops after exactly the throws asked for', async () => {
    const session = (await api(stack.baseUrl, 'POST', '/api/sessions', { name: 'subject program' })).json;
    await waitFor(async () => (await api(stack.baseUrl, 'GET', `/api/sessions/${session.id}`)).json.catching?.arm?.measured_joints_rad,
      HANG_MS, 'the arm to report');
    const link = `${stack.baseUrl}${session.join_url}`;
    const subject = spawnSubject(['--join-url', link, '--skill', 'expert', '--seed', '3', '--throws', '2']);
    await waitFor(() => subject.stderr.includes('joined') || subject.exit, HANG_MS, 'the subject to join');
    assert.equal(subject.exit, null, subject.report());
    const joined = await waitFor(async () => {
      const consoles = (await api(stack.baseUrl, 'GET', `/api/sessions/${session.id}`)).json.consoles;
      return consoles?.operators >= 1 ? consoles : null;
    }, HANG_MS, 'the subject to hold an operator slot');
    assert.equal(joined.operators, 1);

    // Six throws asked for at once: the launcher fires them one after another,
    // faster than the subject returns home after each.
    for (let i = 0; i < 6; i += 1) {
      assert.equal((await api(stack.baseUrl, 'POST', `/api/sessions/${session.id}/throws`)).status, 202);
    }
    const exit = await exitOf(subject);
    assert.equal(exit.code, 0, subject.report());
    const final = finalLine(subject);
    assert.equal(final.throws_finished, 2, subject.report());
    assert.ok(final.throws_reached_for <= 2, `reached for ${final.throws_reached_for} of 2`);
    assert.ok(final.targets_sent > 0);
  });

  test('refuses a watch link and a link without its token, naming why', async () => {
    const watch = spawnSubject(['--join-url', `${stack.baseUrl}/?session=1&watch=abc`]);
    assert.equal((await exitOf(watch)).code, 2, watch.report());
    assert.match(watch.stderr, /watch link: it observes and cannot operate/);
    const bare = spawnSubject(['--join-url', `${stack.baseUrl}/?session=1`]);
    assert.equal((await exitOf(bare)).code, 2, bare.report());
    assert.match(bare.stderr, /has no token=JOIN/);
    const both = spawnSubject(['--join-url', `${stack.baseUrl}/?session=1&token=t`, '--session', '1']);
    assert.equal((await exitOf(both)).code, 2, both.report());
    assert.match(both.stderr, /excludes/);
  });
});
