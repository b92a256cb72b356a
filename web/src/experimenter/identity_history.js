// A subject's identity as the forms ask for it and its history as the edit
// form shows it (GET /api/subjects/{id}/identity/history). Pure but for the
// clock read by localDate().
import { h } from './dom.js';
import { localDateTime } from './time_text.js';

export const IDENTITY_FIELDS = {
  full_name: 'full name',
  contact: 'contact',
  consent_given_at: 'consent date',
  consent_document: 'consent document',
};

const pad = (n) => String(n).padStart(2, '0');

// The experimenter's own date as a date input takes it: the latest consent
// date the form offers (the server takes up to its UTC date plus a day).
export function localDate(at = new Date()) {
  return `${at.getFullYear()}-${pad(at.getMonth() + 1)}-${pad(at.getDate())}`;
}

export function changeText(c) {
  const was = c.old_value === null ? '(not given)' : c.old_value;
  return `${IDENTITY_FIELDS[c.field] ?? c.field}: ${was} → ${c.new_value}`;
}

export function identityHistoryTable(subjectId, changes) {
  if (!changes.length) return h('p', { class: 'muted', id: 'identity-history', dataset: { subjectId } }, 'no identity given yet');
  return h('table', { class: 'data', id: 'identity-history', dataset: { subjectId, changes: changes.length } },
    h('thead', {}, h('tr', {}, ['when', 'by', 'change'].map((t) => h('th', {}, t)))),
    h('tbody', {}, changes.map((c) => h('tr', { dataset: { changeId: c.id, field: c.field } },
      h('td', {}, localDateTime(c.changed_at)), h('td', {}, c.changed_by), h('td', {}, changeText(c))))));
}
