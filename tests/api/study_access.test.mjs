// Who reads the study data (docs/access.md): every route that tells anything
// about the subjects — answers, schedules, notes, trials, recorded streams,
// analyses, replays — needs the experimenter's token or an observer token
// the experimenter made; an observer token reads and never writes, and once
// revoked or expired it is refused saying which; watching a live session
// needs its watch link. The routes come from the server's own table
// (--print-routes), so a route added later is covered without naming it.

import assert from 'node:assert/strict';
import crypto from 'node:crypto';
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import { after, before, describe, test } from 'node:test';
import { api, operatorUrl, serverBinary, startStack, waitFor } from '../lib/stack.mjs';
import { CONSENT_DATE } from '../lib/subjects.mjs';
import { openSocket, upgradeStatus } from '../lib/socket.mjs';
import { query } from '../lib/sqlite.mjs';

const table = JSON.parse(execFileSync(serverBinary, ['--print-routes'], { encoding: 'utf8' }));

// What anyone may read: nothing in these says anything about a subject.
const OPEN = ['GET /api/health', 'GET /api/version', 'GET /api/world', 'GET /api/protocols', 'GET /api/sessions',
  'GET /api/sessions/{id}'];
const name = (r) => `${r.method} ${r.path}`;

describe('study data need a token', () => {
  let stack;
  let ids;
  let observer;
  const path = (r) => r.path.replace('{id}', String(ids[r.path.split('/')[2]]));

  before(async () => {
    stack = await startStack();
    const study = (await api(stack.baseUrl, 'POST', '/api/studies', { name: 'private', protocol: 'experiment-4' })).json;
    const subject = (await api(stack.baseUrl, 'POST', `/api/studies/${study.id}/subjects`, {
      code: 'S01', age: 41, sex: 'female', handedness: 'left', familiarity: { ball_sports: 3, video_games: 1, rc_models: 0 },
      identity: { full_name: 'Ada Example', consent_given_at: CONSENT_DATE },
    })).json;
    const studySession = (await api(stack.baseUrl, 'POST', `/api/studies/${study.id}/sessions`, { subject_id: subject.id })).json;
    assert.equal((await api(stack.baseUrl, 'POST', `/api/study-sessions/${studySession.id}/notes`, { text: 'S01 said the left eye tires' })).status, 201);
    const session = (await api(stack.baseUrl, 'POST', '/api/sessions', { name: 'recorded' })).json;
    // Something recorded, so the session's replay has a stretch to play.
    await waitFor(() => query(stack.dbPath, `SELECT count(*) AS n FROM odometry WHERE session_id = ${session.id}`)[0].n >= 5, 10000, 'odometry recorded');
    const trial = query(stack.dbPath, 'SELECT min(id) AS id FROM trials')[0].id;
    observer = (await api(stack.baseUrl, 'POST', '/api/observer-tokens', { label: 'a colleague' })).json;
    ids = { sessions: session.id, studies: study.id, subjects: subject.id, 'study-sessions': studySession.id, trials: trial,
      exports: 1, 'observer-tokens': observer.id };
  });
  after(async () => {
    await stack?.stop();
  });

  const readers = () => table.filter((r) => r.method === 'GET' && !OPEN.includes(name(r)) && !r.path.startsWith('/ws/sessions/'));

  test('every GET route but the open ones refuses a caller without a token (401), the replays too', async () => {
    const routes = readers();
    assert.ok(routes.length >= 18, `${routes.length} routes read about subjects`);
    for (const r of routes) {
      if (r.websocket) {
        const url = `${stack.wsUrl}${r.path.replace('{id}', String(r.path.includes('trials') ? ids.trials : ids.sessions))}`;
        assert.equal(await upgradeStatus(url), 401, `${name(r)} without a token`);
        continue;
      }
      const res = await api(stack.baseUrl, 'GET', path(r), undefined, { token: null });
      assert.equal(res.status, 401, `${name(r)} without a token: ${res.status} ${res.text.slice(0, 200)}`);
      assert.equal(res.headers.get('www-authenticate'), 'Bearer realm="leadtime"');
      assert.ok(!res.text.includes('Ada') && !res.text.includes('41') && !res.text.includes('tires'), `${name(r)} told something: ${res.text}`);
    }
  });

  test('the open routes say nothing about the subject', async () => {
    const active = (await api(stack.baseUrl, 'GET', `/api/sessions/${ids.sessions}`, undefined, { token: null })).json;
    assert.equal(active.status, 'active');
    for (const r of table.filter((x) => OPEN.includes(name(x)))) {
      const res = await api(stack.baseUrl, 'GET', path(r), undefined, { token: null });
      assert.notEqual(res.status, 401, name(r));
      for (const secret of ['S01', 'Ada', 'female', 'tires']) assert.ok(!res.text.includes(secret), `${name(r)} tells '${secret}'`);
    }
  });

  test('the experimenter\'s token and an observer token read every one of them (200)', async () => {
    assert.match(observer.token, /^[0-9a-f]{64}$/);
    assert.equal(observer.url, `/experimenter.html?token=${observer.token}`);
    for (const token of [stack.token, observer.token]) {
      for (const r of readers().filter((x) => !x.websocket)) {
        const res = await api(stack.baseUrl, 'GET', path(r), undefined, { token });
        const refused = [401, 403].includes(res.status);
        // The experimenter's own routes refuse an observer, 403; everything else answers.
        const mine = r.who === 'experimenter';
        if (token === observer.token && mine) assert.equal(res.status, 403, `${name(r)} with an observer token: ${res.text}`);
        else assert.ok(!refused, `${name(r)}: ${res.status} ${res.text.slice(0, 200)}`);
      }
      const subject = await api(stack.baseUrl, 'GET', `/api/subjects/${ids.subjects}`, undefined, { token });
      assert.equal(subject.status, 200);
      assert.deepEqual([subject.json.age, subject.json.sex, subject.json.handedness], [41, 'female', 'left']);
      const notes = await api(stack.baseUrl, 'GET', `/api/study-sessions/${ids['study-sessions']}/notes`, undefined, { token });
      assert.equal(notes.json.notes[0].text, 'S01 said the left eye tires');
      const replay = await openSocket(`${stack.wsUrl}/ws/replay/sessions/${ids.sessions}?token=${token}`);
      await waitFor(() => replay.frames.some((f) => f.type === 'state'), 5000, 'replay frames');
      replay.ws.close();
    }
    const me = await api(stack.baseUrl, 'GET', '/api/access', undefined, { token: observer.token });
    assert.deepEqual(me.json, { role: 'observer', label: 'a colleague', expires_at: null });
    assert.deepEqual((await api(stack.baseUrl, 'GET', '/api/access')).json, { role: 'experimenter' });
  });

  test('an observer token never writes: 403 on every write and the experimenter\'s reads', async () => {
    const before = query(stack.dbPath, 'SELECT (SELECT count(*) FROM studies) AS studies, (SELECT count(*) FROM notes) AS notes, (SELECT count(*) FROM observer_tokens) AS tokens')[0];
    let writes = 0;
    for (const r of table.filter((x) => !x.websocket && (x.method !== 'GET' || x.who === 'experimenter'))) {
      const res = await api(stack.baseUrl, r.method, path(r), r.method === 'GET' ? undefined : {}, { token: observer.token });
      assert.equal(res.status, 403, `${name(r)} with an observer token: ${res.status} ${res.text}`);
      assert.equal(res.json.error, `an observer token only reads: ${r.method} ${path(r)} needs the experimenter's token`);
      writes += 1;
    }
    assert.ok(writes >= 28, `${writes} routes refused`);
    const afterwards = query(stack.dbPath, 'SELECT (SELECT count(*) FROM studies) AS studies, (SELECT count(*) FROM notes) AS notes, (SELECT count(*) FROM observer_tokens) AS tokens')[0];
    assert.deepEqual(afterwards, before, 'nothing was written');
    const counted = (await api(stack.baseUrl, 'GET', '/api/observer-tokens')).json.refusals;
    assert.ok(counted.read_only >= writes, `${counted.read_only} read-only refusals counted`);
  });

  test('tokens are kept hashed and shown once; a revoked one is refused, 401, saying so and nothing more', async () => {
    const made = (await api(stack.baseUrl, 'POST', '/api/observer-tokens', { label: 'the ethics board' })).json;
    const [row] = query(stack.dbPath, `SELECT * FROM observer_tokens WHERE id = ${made.id}`);
    assert.equal(row.token_sha256, crypto.createHash('sha256').update(made.token).digest('hex'));
    assert.ok(!JSON.stringify(row).includes(made.token));
    assert.ok(!fs.readFileSync(stack.dbPath).includes(made.token), 'the database file holds no token');
    const list = await api(stack.baseUrl, 'GET', '/api/observer-tokens');
    assert.ok(!list.text.includes(made.token), 'the list shows no token');
    const listed = list.json.observer_tokens.find((t) => t.id === made.id);
    assert.deepEqual([listed.label, listed.state, listed.revoked_at, listed.expires_at], ['the ethics board', 'active', null, null]);
    assert.equal((await api(stack.baseUrl, 'GET', '/api/studies', undefined, { token: made.token })).status, 200);
    const revoked = await api(stack.baseUrl, 'DELETE', `/api/observer-tokens/${made.id}`);
    assert.equal(revoked.status, 200);
    assert.equal(revoked.json.state, 'revoked');
    const refusedBefore = (await api(stack.baseUrl, 'GET', '/api/observer-tokens')).json.refusals.revoked;
    for (const route of ['/api/studies', `/api/subjects/${ids.subjects}`, '/api/access']) {
      const res = await api(stack.baseUrl, 'GET', route, undefined, { token: made.token });
      assert.equal(res.status, 401, route);
      assert.deepEqual(res.json, { error: 'the observer token was revoked' });
    }
    assert.equal(await upgradeStatus(`${stack.wsUrl}/ws/replay/sessions/${ids.sessions}?token=${made.token}`), 401);
    const write = await api(stack.baseUrl, 'POST', '/api/studies', { name: 'x', protocol: 'experiment-4' }, { token: made.token });
    assert.deepEqual([write.status, write.json], [401, { error: 'the observer token was revoked' }]);
    assert.equal((await api(stack.baseUrl, 'GET', '/api/observer-tokens')).json.refusals.revoked, refusedBefore + 5);
    assert.equal((await api(stack.baseUrl, 'DELETE', '/api/observer-tokens/999999')).status, 404);
    // The other observer still reads.
    assert.equal((await api(stack.baseUrl, 'GET', '/api/studies', undefined, { token: observer.token })).status, 200);
  });

  test('an expired token is refused, 401, saying so', async () => {
    const made = (await api(stack.baseUrl, 'POST', '/api/observer-tokens', { label: 'for a second', expires_in_s: 1 })).json;
    assert.match(made.expires_at, /^\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d\.\d{3}Z$/);
    const lasted = Date.parse(made.expires_at) - Date.parse(made.created_at);
    assert.ok(Math.abs(lasted - 1000) <= 1, `it lasts ${lasted} ms`);
    const res = await waitFor(async () => {
      const r = await api(stack.baseUrl, 'GET', '/api/studies', undefined, { token: made.token });
      return r.status === 401 ? r : null;
    }, 10000, 'the token to expire', 100);
    assert.deepEqual(res.json, { error: 'the observer token has expired' });
    assert.equal((await api(stack.baseUrl, 'GET', '/api/observer-tokens')).json.observer_tokens.find((t) => t.id === made.id).state, 'expired');
    for (const [body, field] of [[{}, /field 'label'/], [{ label: '' }, /field 'label'/], [{ label: 'x'.repeat(101) }, /field 'label'/],
      [{ label: 'x', expires_in_s: 0 }, /field 'expires_in_s'/], [{ label: 'x', expires_in_s: 'soon' }, /field 'expires_in_s'/], [{ label: 'x', color: 1 }, /color/]]) {
      const bad = await api(stack.baseUrl, 'POST', '/api/observer-tokens', body);
      assert.equal(bad.status, 400, JSON.stringify(body));
      assert.match(bad.json.error, field);
    }
  });

  test('a refusal names no server path', async () => {
    const paths = [stack.tmp, stack.dbPath, stack.keyFile, 'experimenter.token'];
    for (const [method, route] of [['POST', '/api/studies'], ['GET', '/api/exports'], ['GET', '/api/studies'], ['POST', '/api/observer-tokens']]) {
      const res = await api(stack.baseUrl, method, route, method === 'POST' ? {} : undefined, { token: null });
      assert.equal(res.status, 401);
      for (const p of paths) assert.ok(!res.text.includes(p), `${method} ${route} names ${p}: ${res.text}`);
    }
    assert.match((await api(stack.baseUrl, 'POST', '/api/studies', {}, { token: null })).json.error,
      /^POST \/api\/studies needs the experimenter's token: send 'Authorization: Bearer TOKEN'/);
  });

  test('watching a live session needs its watch link: 401 without, 403 with a wrong one, 401 once revoked', async () => {
    // One session drives the agent at a time: the recorded one ends first.
    assert.equal((await api(stack.baseUrl, 'DELETE', `/api/sessions/${ids.sessions}`)).status, 200);
    const session = (await api(stack.baseUrl, 'POST', '/api/sessions', { name: 'watched' })).json;
    const url = `${stack.wsUrl}/ws/sessions/${session.id}`;
    await assert.rejects(openSocket(url), (e) => e.status === 401 && /watch link/.test(e.body));
    await assert.rejects(openSocket(`${url}?observe=1`), (e) => e.status === 401);
    // The experimenter's and an observer's token are not watch links.
    for (const t of [stack.token, observer.token]) await assert.rejects(openSocket(`${url}?watch=${t}`), (e) => e.status === 403);
    assert.deepEqual((await api(stack.baseUrl, 'GET', `/api/sessions/${session.id}/watch-link`)).json,
      { session_id: session.id, watch_token: null, watch_url: null });
    assert.equal((await api(stack.baseUrl, 'POST', `/api/sessions/${session.id}/watch-link`, {}, { token: observer.token })).status, 403);
    const link = await api(stack.baseUrl, 'POST', `/api/sessions/${session.id}/watch-link`, {});
    assert.equal(link.status, 201);
    assert.match(link.json.watch_token, /^[0-9a-f]{64}$/);
    assert.equal(link.json.watch_url, `/?session=${session.id}&watch=${link.json.watch_token}`);
    assert.deepEqual((await api(stack.baseUrl, 'GET', `/api/sessions/${session.id}/watch-link`)).json, link.json);
    assert.ok(!(await api(stack.baseUrl, 'GET', `/api/sessions/${session.id}`, undefined, { token: null })).text.includes(link.json.watch_token));

    const watcher = await openSocket(`${url}?watch=${link.json.watch_token}`);
    const operator = await openSocket(operatorUrl(stack.wsUrl, session));
    await waitFor(() => watcher.frames.filter((f) => f.type === 'state').length >= 3, 5000, 'state frames for the watcher');
    assert.deepEqual(watcher.frames[0], { type: 'role', role: 'observer' });
    assert.deepEqual(operator.frames[0], { type: 'role', role: 'operator' });
    watcher.ws.send(JSON.stringify({ type: 'input', seq: 1, client_time_ms: 1, speed_mps: 0.3, curvature_per_m: 0, source: 'keyboard' }));
    await waitFor(() => watcher.frames.some((f) => f.type === 'error'), 5000, 'the watcher\'s input refused');
    assert.equal(query(stack.dbPath, `SELECT count(*) AS n FROM operator_inputs WHERE session_id = ${session.id}`)[0].n, 0);
    watcher.ws.close();
    operator.ws.close();

    // A new link replaces the old; a revoked one is refused saying so.
    const second = (await api(stack.baseUrl, 'POST', `/api/sessions/${session.id}/watch-link`, {})).json;
    assert.notEqual(second.watch_token, link.json.watch_token);
    await assert.rejects(openSocket(`${url}?watch=${link.json.watch_token}`), (e) => e.status === 401 && /revoked/.test(e.body));
    const again = await openSocket(`${url}?watch=${second.watch_token}`);
    again.ws.close();
    assert.deepEqual((await api(stack.baseUrl, 'DELETE', `/api/sessions/${session.id}/watch-link`)).json,
      { session_id: session.id, watch_token: null, watch_url: null });
    assert.equal((await api(stack.baseUrl, 'DELETE', `/api/sessions/${session.id}/watch-link`)).status, 404, 'none left to revoke');
    await assert.rejects(openSocket(`${url}?watch=${second.watch_token}`), (e) => e.status === 401 && /revoked/.test(e.body));
    assert.equal((await api(stack.baseUrl, 'DELETE', `/api/sessions/${session.id}`)).status, 200);
    assert.equal((await api(stack.baseUrl, 'POST', `/api/sessions/${session.id}/watch-link`, {})).status, 409, 'an ended session has no watch link');
  });
});

describe('study data need a token in an open practice room too', () => {
  test('sessions stay open; subjects, trials and replays do not', async () => {
    const stack = await startStack({ serverArgs: ['--open-practice'] });
    try {
      const session = await api(stack.baseUrl, 'POST', '/api/sessions', {}, { token: null });
      assert.equal(session.status, 201);
      assert.equal(await upgradeStatus(`${stack.wsUrl}/ws/sessions/${session.json.id}`), 101, 'anyone operates');
      assert.equal(await upgradeStatus(`${stack.wsUrl}/ws/sessions/${session.json.id}?observe=1`), 101, 'anyone watches');
      for (const route of ['/api/studies', `/api/sessions/${session.json.id}/samples`, '/api/trials/1']) {
        assert.equal((await api(stack.baseUrl, 'GET', route, undefined, { token: null })).status, 401, route);
      }
      assert.equal(await upgradeStatus(`${stack.wsUrl}/ws/replay/sessions/${session.json.id}`), 401);
    } finally {
      await stack.stop();
    }
  });
});
