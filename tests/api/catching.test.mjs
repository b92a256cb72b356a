// The catching session's API on a real leadtime-server: a server with the
// catching room's map (an arm) takes throws; one without an arm refuses them.

import assert from 'node:assert/strict';
import path from 'node:path';
import { after, before, describe, test } from 'node:test';
import { api, HANG_MS, repoRoot, startStack, waitFor } from '../lib/stack.mjs';

const catchingMap = path.join(repoRoot, 'shared', 'data', 'maps', 'catching.map');

describe('catching room API', () => {
  let stack;

  before(async () => {
    stack = await startStack({ serverArgs: ['--map', catchingMap] });
  });

  after(async () => {
    await stack?.stop();
  });

  test('POST /api/sessions/{id}/throws is accepted with the next throw number', async () => {
    const created = await api(stack.baseUrl, 'POST', '/api/sessions', { name: 'catching' });
    assert.equal(created.status, 201, created.text);
    const id = created.json.id;
    assert.equal((await api(stack.baseUrl, 'GET', `/api/sessions/${id}`)).json.kind, 'catching');
    const first = await api(stack.baseUrl, 'POST', `/api/sessions/${id}/throws`);
    assert.equal(first.status, 202, first.text);
    assert.deepEqual(first.json, { throw_number: 1 });
    const second = await api(stack.baseUrl, 'POST', `/api/sessions/${id}/throws`, {});
    assert.equal(second.status, 202, second.text);
    assert.equal(second.json.throw_number, 2);

    // The session shows the catching block, the arm commanded once the clocks are synchronized.
    const live = await waitFor(async () => {
      const r = await api(stack.baseUrl, 'GET', `/api/sessions/${id}`);
      return r.json.catching && r.json.catching.link.arm_commands_sent > 0 ? r.json : null;
    }, HANG_MS, 'arm commands to flow');
    const c = live.catching;
    assert.equal(c.arm.joints_rad.length, 6);
    assert.ok(c.arm.joints_rad.every(Number.isFinite));
    assert.equal(typeof c.arm.assisted, 'boolean');
    assert.equal(c.informed, true);
    for (const name of ['ball', 'trajectory', 'last_throw']) assert.ok(name in c, `${name} is present`);
    assert.equal(c.link.throws_requested, 2);
    assert.ok(c.link.throw_requests_sent > 0);
    assert.equal(live.link.commands_sent, 0, 'no drive commands in a catching room');

    const get = await api(stack.baseUrl, 'GET', `/api/sessions/${id}/throws`);
    assert.equal(get.status, 405);
    assert.equal(get.headers.get('allow'), 'POST');

    assert.equal((await api(stack.baseUrl, 'DELETE', `/api/sessions/${id}`)).status, 200);
    const ended = await api(stack.baseUrl, 'POST', `/api/sessions/${id}/throws`);
    assert.equal(ended.status, 409);
    assert.match(ended.json.error, /has ended/);
  });

  test('a throw for no session is 404', async () => {
    const r = await api(stack.baseUrl, 'POST', '/api/sessions/999999/throws');
    assert.equal(r.status, 404);
    assert.match(r.json.error, /no session 999999/);
    assert.equal((await api(stack.baseUrl, 'POST', '/api/sessions/x/throws')).status, 404);
  });
});

describe('driving room API', () => {
  let stack;

  before(async () => {
    stack = await startStack();
  });

  after(async () => {
    await stack?.stop();
  });

  test('POST /api/sessions/{id}/throws is 409, naming the missing arm', async () => {
    const created = await api(stack.baseUrl, 'POST', '/api/sessions', {});
    assert.equal(created.status, 201, created.text);
    const r = await api(stack.baseUrl, 'POST', `/api/sessions/${created.json.id}/throws`);
    assert.equal(r.status, 409, r.text);
    assert.match(r.json.error, /room without an arm/);
    const s = await api(stack.baseUrl, 'GET', `/api/sessions/${created.json.id}`);
    assert.equal(s.json.catching, undefined);
  });
});
