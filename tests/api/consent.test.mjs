// Consent on a real leadtime-server (server/experiments/consent.hpp,
// docs/experimenter.md): a study whose protocol is not anonymous registers
// a subject only with the identity, a consent date that is a real date and
// not in the future, age and sex — each refusal a 400 naming its field, and
// nothing written; the identity changes with PATCH and every change is kept
// (GET /api/subjects/{id}/identity/history, the experimenter's alone); an
// anonymous protocol asks for none of it and keeps no name or contact.

import assert from 'node:assert/strict';
import { after, before, describe, test } from 'node:test';
import { api, startServer } from '../lib/stack.mjs';
import { query } from '../lib/sqlite.mjs';
import { CONSENT_DATE, consentedSubject, utcDate } from '../lib/subjects.mjs';

const anonymousProtocol = {
  format: 'leadtime-protocol 1', name: 'anonymous-pilot', task: 'catching', launcher_pattern: 'p.throws',
  anonymous: true, conditions: [{ system: 'A' }],
};

describe('consent', () => {
  let server;
  const count = (sql) => query(server.dbPath, `SELECT count(*) AS n FROM ${sql}`)[0].n;
  const history = async (id, token) => api(server.baseUrl, 'GET', `/api/subjects/${id}/identity/history`, undefined,
    token === undefined ? undefined : { token });

  before(async () => {
    server = await startServer();
  });
  after(async () => {
    await server?.server.stop();
  });

  test('a study not anonymous refuses a subject without identity, consent date, age or sex, naming the field', async () => {
    const study = (await api(server.baseUrl, 'POST', '/api/studies', { name: 'Exp 3 consent', protocol: 'experiment-3' })).json;
    assert.equal(study.protocol.anonymous, false);
    const route = `/api/studies/${study.id}/subjects`;
    const full = consentedSubject('S01');
    const without = (key) => { const b = structuredClone(full); delete b[key]; return b; };
    const withIdentity = (identity) => ({ ...full, identity });
    const cases = [
      [{ code: 'S01' }, 'identity.full_name', /^identity: field 'full_name' is required \(who the subject is, kept apart from the data\): the study's protocol is not anonymous$/],
      [withIdentity({ contact: 'ada@example.org', consent_given_at: CONSENT_DATE }), 'identity.full_name', /identity: field 'full_name' is required/],
      [withIdentity({ full_name: '  ', consent_given_at: CONSENT_DATE }), 'identity.full_name', /^identity: field 'full_name' must not be blank$/],
      [withIdentity({ full_name: 'Ada Example' }), 'identity.consent_given_at', /^identity: field 'consent_given_at' is required \(the date the subject gave consent, YYYY-MM-DD\)/],
      [withIdentity({ full_name: 'Ada Example', consent_given_at: 'yesterday' }), 'identity.consent_given_at',
        /^identity: field 'consent_given_at' must be a date as YYYY-MM-DD, e\.g\. \d{4}-\d{2}-\d{2} \(not "yesterday"\)$/],
      [withIdentity({ full_name: 'Ada Example', consent_given_at: '2026-02-30' }), 'identity.consent_given_at',
        /^identity: field 'consent_given_at' is not a calendar date: 2026-02 has 28 days$/],
      [withIdentity({ full_name: 'Ada Example', consent_given_at: '2025-13-01' }), 'identity.consent_given_at',
        /^identity: field 'consent_given_at' is not a calendar date: there is no month 13$/],
      [withIdentity({ full_name: 'Ada Example', consent_given_at: '2026-12-12T09:00:00Z' }), 'identity.consent_given_at',
        /must be a date as YYYY-MM-DD/],
      [withIdentity({ full_name: 'Ada Example', consent_given_at: utcDate(3) }), 'identity.consent_given_at',
        new RegExp(`^identity: field 'consent_given_at' is in the future: ${utcDate(3)} is after the server's date, \\d{4}-\\d{2}-\\d{2} \\(UTC\\), by more than a day$`)],
      [without('age'), 'age', /^field 'age' is required \(a whole number from 5 to 120\): the study's protocol is not anonymous$/],
      [without('sex'), 'sex', /^field 'sex' is required \(one of "female", "male", "other", "undisclosed"; "undisclosed" when not told\)/],
    ];
    for (const [body, field, pattern] of cases) {
      const r = await api(server.baseUrl, 'POST', route, body);
      assert.equal(r.status, 400, `${JSON.stringify(body)} -> ${r.text}`);
      assert.match(r.json.error, pattern, JSON.stringify(body));
      // The pages show the refusal at the field the message names (web/src/experimenter/field_error.js).
      const named = /^(?:([a-z_]+): )?(?:unknown )?field '([^']+)'/.exec(r.json.error);
      assert.equal(named[1] ? `${named[1]}.${named[2]}` : named[2], field, r.json.error);
    }
    // Refused eleven times: nothing written.
    assert.equal(count(`subjects WHERE study_id = ${study.id}`), 0);
    assert.equal(count('subject_identities'), 0);
    assert.equal(count('subject_identity_changes'), 0);

    // A leap day, and tomorrow (a subject in a time zone ahead of UTC), are consent dates.
    const leap = await api(server.baseUrl, 'POST', route, consentedSubject('S02', { identity: { consent_given_at: '2024-02-29' } }));
    assert.equal(leap.status, 201, leap.text);
    const ahead = await api(server.baseUrl, 'POST', route, consentedSubject('S03', { identity: { consent_given_at: utcDate(1) } }));
    assert.equal(ahead.status, 201, ahead.text);
    assert.equal((await api(server.baseUrl, 'GET', `/api/subjects/${ahead.json.id}/identity`)).json.consent_given_at, utcDate(1));
    assert.equal(count(`subjects WHERE study_id = ${study.id}`), 2);
  });

  test('the identity changes with PATCH and every change is kept, with its old value, when and by whom', async () => {
    const study = (await api(server.baseUrl, 'POST', '/api/studies', { name: 'Exp 4 consent', protocol: 'experiment-4' })).json;
    const made = await api(server.baseUrl, 'POST', `/api/studies/${study.id}/subjects`, consentedSubject('S01', {
      sex: 'female', identity: { full_name: 'Ada Example', contact: 'ada@example.org', consent_document: 'form v2' },
    }));
    assert.equal(made.status, 201, made.text);
    const id = made.json.id;
    assert.equal(made.json.consent_recorded, true);
    assert.ok(!JSON.stringify(made.json).includes('Ada'), 'the subject carries no identity');
    // Registering: one change per field given, each from unset.
    let h = await history(id);
    assert.equal(h.status, 200, h.text);
    assert.equal(h.json.subject_id, id);
    assert.deepEqual(h.json.changes.map((c) => [c.field, c.old_value, c.new_value, c.changed_by]), [
      ['full_name', null, 'Ada Example', 'experimenter'],
      ['contact', null, 'ada@example.org', 'experimenter'],
      ['consent_given_at', null, CONSENT_DATE, 'experimenter'],
      ['consent_document', null, 'form v2', 'experimenter'],
    ]);
    for (const c of h.json.changes) assert.match(c.changed_at, /^\d{4}-\d{2}-\d{2}T\d{2}:\d{2}:\d{2}\.\d{3}Z$/);

    // A change of two fields: two rows, each with the value it replaced.
    const patched = await api(server.baseUrl, 'PATCH', `/api/subjects/${id}`, { identity: { full_name: 'Ada Lovelace', consent_given_at: '2026-12-02' } });
    assert.equal(patched.status, 200, patched.text);
    h = await history(id);
    assert.equal(h.json.changes.length, 6);
    assert.deepEqual(h.json.changes.slice(4).map((c) => [c.field, c.old_value, c.new_value]), [
      ['full_name', 'Ada Example', 'Ada Lovelace'],
      ['consent_given_at', CONSENT_DATE, '2026-12-02'],
    ]);
    assert.ok(h.json.changes[5].id > h.json.changes[3].id);
    const who = (await api(server.baseUrl, 'GET', `/api/subjects/${id}/identity`)).json;
    assert.deepEqual([who.full_name, who.contact, who.consent_given_at, who.consent_document],
      ['Ada Lovelace', 'ada@example.org', '2026-12-02', 'form v2']);
    // The same value again, or answers alone, change nothing of the identity.
    assert.equal((await api(server.baseUrl, 'PATCH', `/api/subjects/${id}`, { identity: { full_name: 'Ada Lovelace' } })).status, 200);
    assert.equal((await api(server.baseUrl, 'PATCH', `/api/subjects/${id}`, { age: 44 })).status, 200);
    assert.equal((await history(id)).json.changes.length, 6);
    // A refused change writes nothing: not the identity, not its history.
    for (const [identity, pattern] of [
      [{ consent_given_at: '2026-02-30' }, /^identity: field 'consent_given_at' is not a calendar date: 2026-02 has 28 days$/],
      [{ consent_given_at: utcDate(3) }, /^identity: field 'consent_given_at' is in the future/],
      [{ full_name: '' }, /^identity: field 'full_name' must not be blank$/],
    ]) {
      const r = await api(server.baseUrl, 'PATCH', `/api/subjects/${id}`, { identity });
      assert.equal(r.status, 400, r.text);
      assert.match(r.json.error, pattern);
    }
    assert.equal((await history(id)).json.changes.length, 6);
    assert.equal((await api(server.baseUrl, 'GET', `/api/subjects/${id}/identity`)).json.consent_given_at, '2026-12-02');
    assert.equal(count(`subject_identity_changes WHERE subject_id = ${id}`), 6);

    // The history is the experimenter's alone, as the identity is.
    const observer = (await api(server.baseUrl, 'POST', '/api/observer-tokens', { label: 'ethics board' })).json;
    const asObserver = await history(id, observer.token);
    assert.equal(asObserver.status, 403, asObserver.text);
    assert.ok(!asObserver.text.includes('Ada'));
    assert.equal((await history(id, null)).status, 401);
    assert.equal((await history(999999)).status, 404);
    assert.match((await history(999999)).json.error, /no subject 999999/);
    // Nor does a subject's record or a listing carry it.
    const listed = (await api(server.baseUrl, 'GET', `/api/studies/${study.id}/subjects`)).json;
    assert.ok(!JSON.stringify(listed).includes('Ada') && !JSON.stringify(listed).includes('Lovelace'));

    // Deleting a subject without a schedule takes its identity and history with it.
    assert.equal((await api(server.baseUrl, 'DELETE', `/api/subjects/${id}`)).status, 200);
    assert.equal(count(`subject_identity_changes WHERE subject_id = ${id}`), 0);
  });

  test('an edit adds the identity fields registration left out, each kept as a change from unset', async () => {
    const study = (await api(server.baseUrl, 'POST', '/api/studies', { name: 'later contact', protocol: 'experiment-3' })).json;
    const made = (await api(server.baseUrl, 'POST', `/api/studies/${study.id}/subjects`, consentedSubject('S01'))).json;
    assert.equal((await history(made.id)).json.changes.length, 2);  // the name and the consent date
    const added = await api(server.baseUrl, 'PATCH', `/api/subjects/${made.id}`, { identity: { contact: 'new@example.org', consent_document: 'form v3' } });
    assert.equal(added.status, 200, added.text);
    const changes = (await history(made.id)).json.changes;
    assert.equal(changes.length, 4);
    assert.deepEqual(changes.slice(2).map((c) => [c.field, c.old_value, c.new_value]),
      [['contact', null, 'new@example.org'], ['consent_document', null, 'form v3']]);
    const who = (await api(server.baseUrl, 'GET', `/api/subjects/${made.id}/identity`)).json;
    assert.deepEqual([who.full_name, who.contact, who.consent_document], ['Subject S01', 'new@example.org', 'form v3']);
  });

  test('an anonymous protocol asks for no identity and keeps no name or contact', async () => {
    const made = await api(server.baseUrl, 'POST', '/api/studies', { name: 'anonymous', protocol_definition: anonymousProtocol });
    assert.equal(made.status, 201, made.text);
    assert.equal(made.json.protocol.anonymous, true);
    const route = `/api/studies/${made.json.id}/subjects`;
    const bare = await api(server.baseUrl, 'POST', route, { code: 'A1' });
    assert.equal(bare.status, 201, bare.text);
    assert.equal(bare.json.consent_recorded, false);
    for (const [identity, pattern] of [
      [{ full_name: 'Ada Example' }, /^identity: field 'full_name' is not kept: the study's protocol is anonymous$/],
      [{ contact: 'ada@example.org' }, /^identity: field 'contact' is not kept: the study's protocol is anonymous$/],
      [{ consent_given_at: '2026-02-30' }, /^identity: field 'consent_given_at' is not a calendar date/],
    ]) {
      const r = await api(server.baseUrl, 'POST', route, { code: 'A2', identity });
      assert.equal(r.status, 400, r.text);
      assert.match(r.json.error, pattern);
      const p = await api(server.baseUrl, 'PATCH', `/api/subjects/${bare.json.id}`, { identity });
      assert.equal(p.status, 400, p.text);
      assert.match(p.json.error, pattern);
    }
    // Consent without a name is kept.
    const consent = await api(server.baseUrl, 'POST', route, { code: 'A3', identity: { consent_given_at: CONSENT_DATE } });
    assert.equal(consent.status, 201, consent.text);
    assert.equal(consent.json.consent_recorded, true);
    assert.deepEqual((await history(consent.json.id)).json.changes.map((c) => c.field), ['consent_given_at']);
    assert.equal(count(`subjects WHERE study_id = ${made.json.id}`), 2);
    assert.equal(count(`subject_identities WHERE subject_id IN (SELECT id FROM subjects WHERE study_id = ${made.json.id})
      AND (full_name IS NOT NULL OR contact IS NOT NULL)`), 0);
    assert.equal(count(`subject_identities WHERE subject_id IN (SELECT id FROM subjects WHERE study_id = ${made.json.id})`), 1);
  });
});
