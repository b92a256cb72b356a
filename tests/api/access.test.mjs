// Access (docs/access.md): the experimenter's token for writes, exports and
// identities; a session's join token to operate it, its watch link to watch
// it; the study data read with a token (tests/api/study_access.test.mjs).

import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { after, before, describe, test } from 'node:test';
import { ChildProcess } from '../lib/processes.mjs';
import { api, HANG_MS, makeKey, operatorUrl, serverBinary, startStack, tempDir, waitFor } from '../lib/stack.mjs';
import { consentedSubject } from '../lib/subjects.mjs';
import { openSocket } from '../lib/socket.mjs';
import { query } from '../lib/sqlite.mjs';

const drive = (seq) => JSON.stringify({ type: 'input', seq, client_time_ms: seq * 50, speed_mps: 0.3, curvature_per_m: 0, source: 'keyboard' });

describe('access', () => {
  let stack;
  before(async () => {
    stack = await startStack();
  });
  after(async () => {
    await stack?.stop();
  });

  test('the server makes a 64-hex-digit token, owner-only, beside the database', () => {
    assert.match(stack.token, /^[0-9a-f]{64}$/);
    const mode = fs.statSync(path.join(stack.tmp, 'experimenter.token')).mode & 0o777;
    assert.equal(mode, 0o600);
    assert.match(stack.server.stderr, /experimenter token made in .*experimenter\.token/);
  });

  test('writes to study data need the token: 401 without, 403 with a wrong one', async () => {
    const none = await api(stack.baseUrl, 'POST', '/api/studies', { name: 'a', protocol: 'experiment-3' }, { token: null });
    assert.equal(none.status, 401);
    assert.equal(none.headers.get('www-authenticate'), 'Bearer realm="leadtime"');
    assert.match(none.json.error, /needs the experimenter's token/);
    const wrong = await api(stack.baseUrl, 'POST', '/api/studies', { name: 'a', protocol: 'experiment-3' }, { token: 'x'.repeat(64) });
    assert.equal(wrong.status, 403);
    assert.match(wrong.json.error, /not the experimenter's/);
    assert.equal(query(stack.dbPath, 'SELECT count(*) AS n FROM studies')[0].n, 0, 'nothing was written');
    const made = await api(stack.baseUrl, 'POST', '/api/studies', { name: 'a', protocol: 'experiment-3' });
    assert.equal(made.status, 201);
    // Nobody reads the study data without a token (an observer's at least).
    assert.equal((await api(stack.baseUrl, 'GET', '/api/studies', undefined, { token: null })).status, 401);
    const list = await api(stack.baseUrl, 'GET', '/api/studies');
    assert.equal(list.status, 200);
    assert.equal(list.json.studies.length, 1);
    const subject = await api(stack.baseUrl, 'POST', `/api/studies/${made.json.id}/subjects`, consentedSubject('S01', { identity: { full_name: 'Ada Example' } }));
    assert.equal(subject.status, 201);
    for (const [method, route, body] of [
      ['PATCH', `/api/subjects/${subject.json.id}`, { age: 30 }],
      ['POST', `/api/subjects/${subject.json.id}/archive`, {}],
      ['DELETE', `/api/studies/${made.json.id}`, undefined],
      ['POST', `/api/studies/${made.json.id}/sessions`, { subject_id: subject.json.id }],
      ['POST', '/api/study-sessions/1/pause', {}],
      ['POST', '/api/trials/1/redo', {}],
    ]) {
      const r = await api(stack.baseUrl, method, route, body, { token: null });
      assert.equal(r.status, 401, `${method} ${route} without a token: ${r.status}`);
    }
    // A subject's identity is the experimenter's alone, even to read.
    const identityRoute = `/api/subjects/${subject.json.id}/identity`;
    assert.equal((await api(stack.baseUrl, 'GET', identityRoute, undefined, { token: null })).status, 401);
    const identity = await api(stack.baseUrl, 'GET', identityRoute);
    assert.equal(identity.status, 200);
    assert.equal(identity.json.full_name, 'Ada Example');
    assert.equal((await api(stack.baseUrl, 'GET', '/api/exports', undefined, { token: null })).status, 401);
  });

  test('sessions are made by the experimenter; the join token is told only to its maker', async () => {
    assert.equal((await api(stack.baseUrl, 'POST', '/api/sessions', {}, { token: null })).status, 401);
    const made = await api(stack.baseUrl, 'POST', '/api/sessions', { name: 'joined' });
    assert.equal(made.status, 201);
    assert.match(made.json.join_token, /^[0-9a-f]{64}$/);
    assert.equal(made.json.join_url, `/?session=${made.json.id}&token=${made.json.join_token}`);
    assert.notEqual(made.json.join_token, stack.token);
    const listed = await api(stack.baseUrl, 'GET', '/api/sessions', undefined, { token: null });
    assert.ok(!listed.text.includes(made.json.join_token), 'the list shows no join token');
    const one = await api(stack.baseUrl, 'GET', `/api/sessions/${made.json.id}`, undefined, { token: null });
    assert.equal(one.status, 200);
    assert.ok(!one.text.includes(made.json.join_token));
    // The operator may ask for a throw with the join token (this room has no
    // arm, so the route itself refuses it: 409, past the access check).
    const throwByOperator = await api(stack.baseUrl, 'POST', `/api/sessions/${made.json.id}/throws`, {}, { token: made.json.join_token });
    assert.equal(throwByOperator.status, 409, throwByOperator.text);
    const throwByNobody = await api(stack.baseUrl, 'POST', `/api/sessions/${made.json.id}/throws`, {}, { token: 'y'.repeat(64) });
    assert.equal(throwByNobody.status, 403);
    assert.equal((await api(stack.baseUrl, 'DELETE', `/api/sessions/${made.json.id}`, undefined, { token: made.json.join_token })).status, 403,
      'the join token does not end the session');
    assert.equal((await api(stack.baseUrl, 'DELETE', `/api/sessions/${made.json.id}`)).status, 200);
  });

  test('a console with the watch link observes: frames come, its input is refused', async () => {
    const session = (await api(stack.baseUrl, 'POST', '/api/sessions', { name: 'watched' })).json;
    const url = `${stack.wsUrl}/ws/sessions/${session.id}`;
    const watch = (await api(stack.baseUrl, 'POST', `/api/sessions/${session.id}/watch-link`, {})).json.watch_token;
    await assert.rejects(openSocket(`${url}?token=${'z'.repeat(64)}`), (e) => e.status === 403);
    await assert.rejects(openSocket(`${url}/haptics`), (e) => e.status === 401);
    await assert.rejects(openSocket(`${url}/haptics?token=${'z'.repeat(64)}`), (e) => e.status === 403);

    const observer = await openSocket(`${url}?watch=${watch}`);
    const operator = await openSocket(operatorUrl(stack.wsUrl, session));
    await waitFor(() => observer.frames.some((f) => f.type === 'state') && operator.frames.some((f) => f.type === 'state'), HANG_MS, 'state frames');
    assert.deepEqual(observer.frames[0], { type: 'role', role: 'observer' });
    assert.deepEqual(operator.frames[0], { type: 'role', role: 'operator' });
    for (let seq = 1; seq <= 5; ++seq) observer.ws.send(drive(seq));
    await waitFor(() => observer.frames.filter((f) => f.type === 'error').length >= 5, HANG_MS, 'five refusals');
    assert.match(observer.frames.find((f) => f.type === 'error').message, /observes: it joined without session \d+'s join token/);
    for (let seq = 101; seq <= 105; ++seq) operator.ws.send(drive(seq));
    await waitFor(() => query(stack.dbPath, `SELECT count(*) AS n FROM operator_inputs WHERE session_id = ${session.id}`)[0].n >= 5, 5000,
      'the operator input recorded');
    const recorded = query(stack.dbPath, `SELECT min(client_seq) AS lo, max(client_seq) AS hi, count(*) AS n FROM operator_inputs WHERE session_id = ${session.id}`)[0];
    assert.deepEqual([recorded.lo, recorded.hi, recorded.n], [101, 105, 5], 'only the operator\'s five inputs were taken');
    assert.equal(operator.frames.filter((f) => f.type === 'error').length, 0);
    observer.ws.close();
    operator.ws.close();
  });
});

describe('access: an open practice room, and a bad token file', () => {
  test('--open-practice lets anyone make and operate sessions, but not write study data', async () => {
    const stack = await startStack({ serverArgs: ['--open-practice'] });
    try {
      const made = await api(stack.baseUrl, 'POST', '/api/sessions', {}, { token: null });
      assert.equal(made.status, 201);
      const plain = await openSocket(`${stack.wsUrl}/ws/sessions/${made.json.id}`);
      await waitFor(() => plain.frames.length > 0, HANG_MS, 'a first frame');
      assert.deepEqual(plain.frames[0], { type: 'role', role: 'operator' });
      plain.ws.close();
      const watching = await openSocket(`${stack.wsUrl}/ws/sessions/${made.json.id}?observe=1`);
      await waitFor(() => watching.frames.length > 0, HANG_MS, 'a first frame');
      assert.deepEqual(watching.frames[0], { type: 'role', role: 'observer' }, '?observe=1 watches');
      watching.ws.close();
      assert.equal((await api(stack.baseUrl, 'POST', '/api/studies', { name: 'b', protocol: 'experiment-3' }, { token: null })).status, 401);
    } finally {
      await stack.stop();
    }
  });

  test('a token file without a usable token stops the start, naming the file', async () => {
    const dir = tempDir();
    const tokenFile = path.join(dir, 'short.token');
    fs.writeFileSync(tokenFile, 'tooshort\n');
    const server = new ChildProcess('server', serverBinary, ['--http-port', '0', '--db', path.join(dir, 'x.db'), '--agent', '127.0.0.1:9',
      '--link-key', makeKey(dir), '--experimenter-token-file', tokenFile]);
    const exit = await server.exited;
    assert.equal(exit.code, 2);
    assert.match(server.stderr, new RegExp(`experimenter token file '${tokenFile.replace(/[.*+?^${}()|[\]\\]/g, '\\$&')}': the token must be at least 32 characters \\(it has 8\\)`));
    fs.rmSync(dir, { recursive: true, force: true });
  });
});
