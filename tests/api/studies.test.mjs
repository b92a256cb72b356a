// Studies and subjects on a real leadtime-server: the protocol templates,
// a study made from one, subjects with their answers and stereo settings,
// identity kept apart, every bad field named, nothing with data deleted.

import assert from 'node:assert/strict';
import { after, before, describe, test } from 'node:test';
import { api, startStack } from '../lib/stack.mjs';
import { consentedSubject } from '../lib/subjects.mjs';
import { query } from '../lib/sqlite.mjs';

describe('studies and subjects', () => {
  let stack;

  before(async () => {
    stack = await startStack();
  });

  after(async () => {
    await stack?.stop();
  });

  test('the protocol templates are listed with their trial counts', async () => {
    const r = await api(stack.baseUrl, 'GET', '/api/protocols');
    assert.equal(r.status, 200, r.text);
    const byName = Object.fromEntries(r.json.protocols.map((p) => [p.name, p]));
    assert.deepEqual(Object.keys(byName).sort(),
      ['driving-course', 'experiment-1', 'experiment-2', 'experiment-3', 'experiment-4']);
    const e3 = byName['experiment-3'];
    assert.deepEqual(e3.conditions.map((c) => c.system), ['A', 'B', 'C']);
    assert.equal(e3.recorded_trials_per_subject, 108);
    assert.equal(e3.trials_per_subject, 164);
    assert.equal(e3.instruction, 'uninformed');
    assert.equal(byName['experiment-4'].instruction, 'informed');
    assert.equal((await api(stack.baseUrl, 'POST', '/api/protocols', {})).status, 405);
  });

  test('a study from a template or a definition, its subjects, identity apart', async () => {
    const made = await api(stack.baseUrl, 'POST', '/api/studies', { name: 'Exp 4 rerun', protocol: 'experiment-4', seed: 7 });
    assert.equal(made.status, 201, made.text);
    const study = made.json;
    assert.equal(study.protocol_name, 'experiment-4');
    assert.equal(study.seed, 7);
    assert.equal(study.subjects, 0);
    assert.deepEqual(study.protocol.conditions.map((c) => c.system), ['A', 'C']);

    const custom = await api(stack.baseUrl, 'POST', '/api/studies', {
      name: 'pilot',
      protocol_definition: {
        format: 'leadtime-protocol 1', name: 'pilot', task: 'catching', launcher_pattern: 'p.throws',
        conditions: [{ system: 'A', practice_trials: 2 }, { system: 'D' }],
      },
    });
    assert.equal(custom.status, 201, custom.text);
    assert.equal(custom.json.protocol.conditions[0].practice_trials, 2);

    const subject = await api(stack.baseUrl, 'POST', `/api/studies/${study.id}/subjects`, {
      code: 'S01', age: 27, sex: 'female', handedness: 'left',
      familiarity: { ball_sports: 3, video_games: 1, rc_models: 0 },
      stereo: { eye_separation_mm: 61.5, zero_parallax_m: 3, screen_width_m: 0.52, mode: 'anaglyph' },
      identity: { full_name: 'Ada Example', contact: 'ada@example.org', consent_given_at: '2026-12-12', consent_document: 'form v2' },
    });
    assert.equal(subject.status, 201, subject.text);
    const s = subject.json;
    assert.equal(s.code, 'S01');
    assert.equal(s.age, 27);
    assert.deepEqual(s.familiarity, { ball_sports: 3, video_games: 1, rc_models: 0 });
    assert.equal(s.stereo.eye_separation_mm, 61.5);
    assert.equal(s.consent_recorded, true);
    assert.ok(!('identity' in s) && !JSON.stringify(s).includes('Ada'), 'the subject carries no identity');
    const listed = (await api(stack.baseUrl, 'GET', `/api/studies/${study.id}/subjects`)).json.subjects;
    assert.equal(listed.length, 1);
    assert.ok(!JSON.stringify(listed).includes('Ada'));
    const who = await api(stack.baseUrl, 'GET', `/api/subjects/${s.id}/identity`);
    assert.equal(who.json.full_name, 'Ada Example');
    assert.equal(who.json.consent_document, 'form v2');
    // In the database the identity is in its own table.
    assert.equal(query(stack.dbPath, `SELECT COUNT(*) AS n FROM subject_identities WHERE subject_id = ${s.id}`)[0].n, 1);

    // Stereo settings change with PATCH; the rest stays.
    const patched = await api(stack.baseUrl, 'PATCH', `/api/subjects/${s.id}`, { stereo: { mode: 'top-bottom' } });
    assert.equal(patched.status, 200, patched.text);
    assert.equal(patched.json.stereo.mode, 'top-bottom');
    assert.equal(patched.json.stereo.eye_separation_mm, 61.5);
    assert.equal(patched.json.age, 27);

    // A study with subjects is kept: archive it; an archived study takes no subjects.
    const del = await api(stack.baseUrl, 'DELETE', `/api/studies/${study.id}`);
    assert.equal(del.status, 409);
    assert.match(del.json.error, /has 1 subjects: it is kept; archive it instead/);
    assert.equal((await api(stack.baseUrl, 'POST', `/api/studies/${study.id}/archive`)).json.status, 'archived');
    const late = await api(stack.baseUrl, 'POST', `/api/studies/${study.id}/subjects`, consentedSubject('S02'));
    assert.equal(late.status, 409);
    assert.match(late.json.error, /archived/);
    // A study without subjects can go.
    assert.equal((await api(stack.baseUrl, 'DELETE', `/api/studies/${custom.json.id}`)).status, 200);
    assert.equal((await api(stack.baseUrl, 'GET', `/api/studies/${custom.json.id}`)).status, 404);
  });

  test('every bad field is named', async () => {
    const study = (await api(stack.baseUrl, 'POST', '/api/studies', { name: 'checks', protocol: 'experiment-3' })).json;
    const cases = [
      ['/api/studies', {}, 400, /field 'name' is required/],
      ['/api/studies', { name: 'x' }, 400, /field 'protocol' name a protocol template/],
      ['/api/studies', { name: 'x', protocol: 'experiment-9' }, 400, /'experiment-9' is not a protocol template/],
      ['/api/studies', { name: 'checks', protocol: 'experiment-3' }, 409, /a study named 'checks' exists already/],
      ['/api/studies', { name: 'x', protocol_definition: { format: 'leadtime-protocol 1', name: 'x', task: 'catching', conditions: [{ system: 'Q' }] } },
        400, /protocol_definition.*conditions\[0\]: field 'system' "Q" is not a catching system/],
      ['/api/studies', { name: 'x', protocol: 'experiment-3', seed: -1 }, 400, /field 'seed' must be a whole number/],
      ['/api/studies', '{"name": "x", "protocol": "experiment-3", "seed": 1e400}', 400, /malformed JSON body.*number overflow/],
      [`/api/studies/${study.id}/subjects`, {}, 400, /field 'code' is required/],
      [`/api/studies/${study.id}/subjects`, { code: 'Jane Doe' }, 400, /field 'code' must be 1–32 letters.*a pseudonym/],
      [`/api/studies/${study.id}/subjects`, { code: 'S9', age: 3 }, 400, /field 'age' must be a whole number from 5 to 120/],
      [`/api/studies/${study.id}/subjects`, { code: 'S9', sex: 'f' }, 400, /field 'sex' must be one of "female"/],
      [`/api/studies/${study.id}/subjects`, { code: 'S9', familiarity: { ball_sports: 5 } }, 400, /familiarity: field 'ball_sports' must be a whole number from 0 to 4/],
      [`/api/studies/${study.id}/subjects`, { code: 'S9', stereo: { eye_separation_mm: 500 } }, 400, /stereo: field 'eye_separation_mm' must be a number from 10 to 100/],
      [`/api/studies/${study.id}/subjects`, { code: 'S9', stereo: { mode: 'holo' } }, 400, /stereo: field 'mode' must be one of/],
      [`/api/studies/${study.id}/subjects`, { code: 'S9', identity: { ssn: '1' } }, 400, /identity: unknown field 'ssn'/],
      [`/api/studies/${study.id}/subjects`, { code: 'S9', nick: 'x' }, 400, /unknown field 'nick'/],
      ['/api/studies/999999/subjects', { code: 'S9' }, 404, /no study 999999/],
    ];
    for (const [route, body, status, pattern] of cases) {
      const r = await api(stack.baseUrl, 'POST', route, body);
      assert.equal(r.status, status, `${route} ${JSON.stringify(body)} -> ${r.text}`);
      assert.match(r.json.error, pattern, `${route} ${JSON.stringify(body)}`);
    }
    // A refused subject leaves nothing behind.
    assert.equal((await api(stack.baseUrl, 'GET', `/api/studies/${study.id}/subjects`)).json.subjects.length, 0);
    const s = (await api(stack.baseUrl, 'POST', `/api/studies/${study.id}/subjects`, consentedSubject('S1'))).json;
    const rename = await api(stack.baseUrl, 'PATCH', `/api/subjects/${s.id}`, { code: 'S2' });
    assert.equal(rename.status, 400);
    assert.match(rename.json.error, /field 'code' cannot change/);
    assert.equal((await api(stack.baseUrl, 'PUT', `/api/subjects/${s.id}`, {})).status, 405);
    assert.equal((await api(stack.baseUrl, 'GET', '/api/subjects/0')).status, 404);
    assert.equal((await api(stack.baseUrl, 'GET', '/api/subjects/999999')).status, 404);
    // Without a schedule a subject may be deleted, identity and all.
    assert.equal((await api(stack.baseUrl, 'DELETE', `/api/subjects/${s.id}`)).status, 200);
    assert.equal((await api(stack.baseUrl, 'GET', `/api/subjects/${s.id}`)).status, 404);
  });
});
