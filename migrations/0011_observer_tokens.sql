-- Observer tokens (docs/access.md): read-only access to the study data that
-- the experimenter makes, labels and revokes. Only a token's SHA-256 is
-- kept: the token itself is shown once, when it is made. A revoked or
-- expired token stays, so a refusal can say which it was.

CREATE TABLE observer_tokens (
  id            INTEGER PRIMARY KEY AUTOINCREMENT,
  label         TEXT    NOT NULL CHECK (length(label) BETWEEN 1 AND 100),
  token_sha256  TEXT    NOT NULL UNIQUE CHECK (length(token_sha256) = 64),
  created_at    TEXT    NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now')),
  expires_at    TEXT,               -- UTC, as created_at; NULL: until revoked
  revoked_at    TEXT
);
