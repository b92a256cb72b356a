// docs/openapi.json and the server's routes in step. The server's route
// table (leadtime-server --print-routes, server/http/routes.cpp) and the
// document list the same paths and methods both ways, with the same
// security; then, against a running server, every documented path answers
// each documented method (never "no route" or 405), and answers every other
// method 405 with an Allow header listing exactly the documented ones — a
// route added, removed or given another method or rule without the document
// fails here.

import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import { after, before, describe, test } from 'node:test';
import { api, HANG_MS, repoRoot, serverBinary, startServer, waitFor } from '../lib/stack.mjs';
import { consentedSubject } from '../lib/subjects.mjs';
import { query } from '../lib/sqlite.mjs';

const doc = JSON.parse(fs.readFileSync(path.join(repoRoot, 'docs', 'openapi.json'), 'utf8'));
const verbs = ['get', 'post', 'patch', 'delete', 'put'];

// The document's security of a route, from its rule (server/http/access.hpp).
const securityOf = {
  anyone: [],
  reader: ['experimenter', 'observer'],
  experimenter: ['experimenter'],
  experimenter_or_practice: ['experimenter'],
  experimenter_or_operator: ['experimenter', 'joinToken'],
};

describe('the server\'s route table', () => {
  const table = JSON.parse(execFileSync(serverBinary, ['--print-routes'], { encoding: 'utf8' }));
  const apiRoutes = table.filter((r) => !r.websocket);

  test('gives every route a rule', () => {
    assert.ok(table.length >= 52, `${table.length} routes`);
    for (const r of table) {
      assert.ok(r.who && r.who !== 'unset', `${r.method} ${r.path} has no rule`);
      assert.equal(typeof r.rule, 'string', `${r.method} ${r.path}`);
    }
    for (const r of table) assert.match(r.path, r.websocket ? /^\/ws\// : /^\/api\//, `${r.method} ${r.path}`);
    assert.deepEqual(table.filter((r) => r.websocket).map((r) => `${r.method} ${r.path} ${r.who}`), [
      'GET /ws/sessions/{id} watcher_or_operator',
      'GET /ws/sessions/{id}/haptics session_operator',
      'GET /ws/replay/trials/{id} reader',
      'GET /ws/replay/sessions/{id} reader',
    ]);
  });

  test('and the document list the same paths and methods, both ways', () => {
    for (const r of apiRoutes) {
      assert.ok(doc.paths[r.path]?.[r.method.toLowerCase()], `${r.method} ${r.path} is served but not documented`);
    }
    for (const [p, item] of Object.entries(doc.paths)) {
      for (const v of verbs.filter((x) => x in item)) {
        assert.ok(apiRoutes.some((r) => r.path === p && r.method === v.toUpperCase()),
          `${v.toUpperCase()} ${p} is documented but not served`);
      }
    }
  });

  test('and the document give each route the same security', () => {
    for (const r of apiRoutes) {
      assert.ok(r.who in securityOf, `${r.method} ${r.path}: rule ${r.who} on an API route`);
      const documented = (doc.paths[r.path][r.method.toLowerCase()].security ?? []).flatMap(Object.keys).sort();
      assert.deepEqual(documented, [...securityOf[r.who]].sort(), `security of ${r.method} ${r.path} (rule ${r.who})`);
    }
  });
});

describe('the OpenAPI document', () => {
  let server;
  let ids;

  before(async () => {
    server = await startServer();
    // Real things for the {id}s, so documented methods reach their handlers.
    const study = (await api(server.baseUrl, 'POST', '/api/studies', { name: 'openapi', protocol: 'experiment-4' })).json;
    const subject = (await api(server.baseUrl, 'POST', `/api/studies/${study.id}/subjects`, consentedSubject('S1'))).json;
    const studySession = (await api(server.baseUrl, 'POST', `/api/studies/${study.id}/sessions`, { subject_id: subject.id })).json;
    const session = (await api(server.baseUrl, 'POST', '/api/sessions', {})).json;
    assert.equal((await api(server.baseUrl, 'POST', `/api/sessions/${session.id}/watch-link`, {})).status, 201);
    const observer = (await api(server.baseUrl, 'POST', '/api/observer-tokens', { label: 'openapi' })).json;
    const trial = query(server.dbPath, 'SELECT min(id) AS id FROM trials')[0].id;
    // A finished export, so its file is there to fetch.
    const exported = (await api(server.baseUrl, 'POST', '/api/exports', { scope: 'study', id: study.id })).json;
    await waitFor(async () => (await api(server.baseUrl, 'GET', `/api/exports/${exported.id}`)).json?.state === 'done',
      HANG_MS, 'the export to finish');
    ids = { sessions: session.id, studies: study.id, subjects: subject.id, 'study-sessions': studySession.id, trials: trial, exports: exported.id,
      'observer-tokens': observer.id };
  });

  after(async () => {
    await server?.server.stop();
  });

  const concrete = (p) => p.replace(/^\/api\/([a-z-]+)\/\{id\}/, (_, kind) => `/api/${kind}/${ids[kind]}`);

  test('is OpenAPI 3 with every path under /api', () => {
    assert.match(doc.openapi, /^3\./);
    assert.ok(Object.keys(doc.paths).length >= 20);
    for (const p of Object.keys(doc.paths)) assert.match(p, /^\/api\//);
  });

  test('every other method is 405 with exactly the documented methods allowed', async () => {
    for (const [p, item] of Object.entries(doc.paths)) {
      const documented = verbs.filter((v) => v in item);
      const allow = documented.map((v) => v.toUpperCase()).sort().join(', ');
      for (const v of verbs.filter((x) => !documented.includes(x))) {
        const r = await api(server.baseUrl, v.toUpperCase(), concrete(p));
        assert.equal(r.status, 405, `${v.toUpperCase()} ${p} -> ${r.status} ${r.text}`);
        const got = (r.headers.get('allow') || '').split(',').map((s) => s.trim()).sort().join(', ');
        assert.equal(got, allow, `Allow of ${p}`);
      }
    }
  });

  test('the documented security is the server\'s: each method so marked is 401 without a token, no other is', async () => {
    let marked = 0;
    for (const [p, item] of Object.entries(doc.paths)) {
      for (const v of verbs.filter((x) => x in item)) {
        const needs = (item[v].security ?? []).some((s) => 'experimenter' in s);
        for (const scheme of (item[v].security ?? []).flatMap(Object.keys)) assert.ok(scheme in doc.components.securitySchemes, scheme);
        const target = v === 'get' ? concrete(p) : p.replace('{id}', '999999');
        const r = await api(server.baseUrl, v.toUpperCase(), target, v === 'get' ? undefined : {}, { token: null });
        assert.equal(r.status === 401, needs, `${v.toUpperCase()} ${target} without a token: ${r.status} ${r.text}`);
        if (needs) marked += 1;
      }
    }
    assert.ok(marked >= 42, `${marked} methods need a token`);
  });

  test('every documented method reaches a handler', async () => {
    // Read-only methods only on the real ids (the writes are exercised by their own tests);
    // writes go to an id that does not exist, which a handler answers 404 naming the thing.
    for (const [p, item] of Object.entries(doc.paths)) {
      for (const v of verbs.filter((x) => x in item)) {
        const target = v === 'get' ? concrete(p) : p.replace('{id}', '999999');
        const r = await api(server.baseUrl, v.toUpperCase(), target, v === 'get' ? undefined : {});
        assert.notEqual(r.status, 405, `${v.toUpperCase()} ${target}`);
        assert.ok(!/no route for/.test(r.json?.error ?? ''), `${v.toUpperCase()} ${target}: ${r.text}`);
        // No world map here; the trial, just scheduled, has not run (nothing recorded).
        const expected = { '/api/world': 404, '/api/trials/{id}/samples': 409 }[p] ?? 200;
        if (v === 'get') assert.equal(r.status, expected, `${v.toUpperCase()} ${target}: ${r.text}`);
      }
    }
  });
});
