// The identity history's pure parts in node (web/src/experimenter/identity_history.js):
// the latest consent date the registration form offers, the server's UTC
// stamps in local time (the pages' one formatter), and each change in words.

import assert from 'node:assert/strict';
import { test } from 'node:test';
import { changeText, IDENTITY_FIELDS, localDate } from '../../web/src/experimenter/identity_history.js';
import { localDateTime } from '../../web/src/experimenter/time_text.js';

test('the consent date input offers no day after the local date', () => {
  assert.equal(localDate(new Date(2024, 1, 29, 23, 59)), '2024-02-29');
  assert.equal(localDate(new Date(2026, 0, 5)), '2026-01-05');
  assert.match(localDate(), /^\d{4}-\d{2}-\d{2}$/);
});

test('a change is told in local time, field by field, an unset value said so', () => {
  const at = '2026-12-24T17:05:09.123Z';
  const local = new Date(at);
  const pad = (n) => String(n).padStart(2, '0');
  // The pages' one formatter (time_text.js), which names the zone.
  assert.match(localDateTime(at), new RegExp(`^${localDate(local)} ${pad(local.getHours())}:${pad(local.getMinutes())}:09 \\S+$`));
  assert.equal(localDateTime('not a time'), '—');
  assert.equal(changeText({ field: 'full_name', old_value: null, new_value: 'Ada' }), 'full name: (not given) → Ada');
  assert.equal(changeText({ field: 'consent_given_at', old_value: '2026-12-01', new_value: '2026-12-02' }),
    'consent date: 2026-12-01 → 2026-12-02');
  // Every field the server keeps a history of has words.
  assert.deepEqual(Object.keys(IDENTITY_FIELDS), ['full_name', 'contact', 'consent_given_at', 'consent_document']);
});
