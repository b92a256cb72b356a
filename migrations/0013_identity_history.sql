-- Every change of a subject's identity (who they are and their consent,
-- subject_identities), one row per field changed: the value before and
-- after, when, and the role of the token that changed it (docs/access.md:
-- only the experimenter writes an identity). Kept as the identity is: in a
-- table of its own that no listing or export reads, shown only by
-- GET /api/subjects/{id}/identity/history to the experimenter. The first
-- rows of a subject are its registration (old_value NULL).
CREATE TABLE subject_identity_changes (
  id          INTEGER PRIMARY KEY AUTOINCREMENT,
  subject_id  INTEGER NOT NULL REFERENCES subjects(id),
  changed_at  TEXT    NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now')),
  changed_by  TEXT    NOT NULL CHECK (changed_by IN ('experimenter')),
  field       TEXT    NOT NULL CHECK (field IN ('full_name', 'contact', 'consent_given_at', 'consent_document')),
  old_value   TEXT,             -- NULL: not given before
  new_value   TEXT    NOT NULL,
  CHECK (old_value IS NULL OR old_value <> new_value)
);

CREATE INDEX subject_identity_changes_by_subject ON subject_identity_changes(subject_id, id);
