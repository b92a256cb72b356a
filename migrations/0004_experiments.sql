-- Experiments (thesis §4.4–4.7; docs/protocols.md): studies run a
-- protocol (server/experiments/protocol.hpp, stored as loaded), subjects are
-- pseudonymous codes within a study, whatever identifies a person is kept
-- apart from trial data, and sessions may be catching ones and belong to a
-- study's subject. Scheduling, blocks and trials build on these tables.

-- Sessions in a room with an arm are catching sessions. SQLite cannot change
-- a CHECK in place: the table is rebuilt, its rows and ids kept (migrations
-- run with foreign keys off and every reference checked before commit).
CREATE TABLE sessions_rebuilt (
  id          INTEGER PRIMARY KEY AUTOINCREMENT,
  name        TEXT    NOT NULL,
  kind        TEXT    NOT NULL CHECK (kind IN ('driving', 'catching')),
  agent       TEXT    NOT NULL,              -- HOST:PORT of the robot agent
  status      TEXT    NOT NULL CHECK (status IN ('active', 'ended')),
  virtual_delay_ms REAL NOT NULL,
  created_at  TEXT    NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now')),
  ended_at    TEXT
);
INSERT INTO sessions_rebuilt(id, name, kind, agent, status, virtual_delay_ms, created_at, ended_at)
  SELECT id, name, kind, agent, status, virtual_delay_ms, created_at, ended_at FROM sessions;
DROP TABLE sessions;
ALTER TABLE sessions_rebuilt RENAME TO sessions;

CREATE TABLE studies (
  id            INTEGER PRIMARY KEY AUTOINCREMENT,
  name          TEXT    NOT NULL UNIQUE,
  protocol_name TEXT    NOT NULL,
  protocol_json TEXT    NOT NULL,   -- the protocol as it was when the study was made
  seed          INTEGER NOT NULL,   -- for every random choice the scheduler makes
  status        TEXT    NOT NULL DEFAULT 'active' CHECK (status IN ('active', 'archived')),
  created_at    TEXT    NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now'))
);

-- A study's subject: a pseudonymous code and the answers the analyses use.
-- Familiarity answers are 0 (none) to 4 (very familiar).
CREATE TABLE subjects (
  id            INTEGER PRIMARY KEY AUTOINCREMENT,
  study_id      INTEGER NOT NULL REFERENCES studies(id),
  code          TEXT    NOT NULL,
  age           INTEGER CHECK (age BETWEEN 5 AND 120),
  sex           TEXT    CHECK (sex IN ('female', 'male', 'other', 'undisclosed')),
  handedness    TEXT    CHECK (handedness IN ('right', 'left', 'ambidextrous')),
  familiarity_ball_sports INTEGER CHECK (familiarity_ball_sports BETWEEN 0 AND 4),
  familiarity_video_games INTEGER CHECK (familiarity_video_games BETWEEN 0 AND 4),
  familiarity_rc_models   INTEGER CHECK (familiarity_rc_models BETWEEN 0 AND 4),
  -- Personal stereo settings (the console's stereo panel).
  stereo_eye_separation_mm REAL,
  stereo_zero_parallax_m   REAL,
  stereo_screen_width_m    REAL,
  stereo_mode              TEXT,
  status        TEXT    NOT NULL DEFAULT 'active' CHECK (status IN ('active', 'archived')),
  created_at    TEXT    NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now')),
  UNIQUE (study_id, code)
);

-- Who a subject is and their consent: apart from everything recorded, so
-- exports and analyses never carry it.
CREATE TABLE subject_identities (
  subject_id    INTEGER PRIMARY KEY REFERENCES subjects(id),
  full_name     TEXT,
  contact       TEXT,
  consent_given_at TEXT,            -- ISO 8601, when the subject signed
  consent_document TEXT             -- which form, e.g. its version
);

-- Each subject's order of the study's conditions: a row of the balanced
-- Latin square (server/experiments/latin_square.hpp). A cancelled
-- assignment gives its row back.
CREATE TABLE square_assignments (
  study_id      INTEGER NOT NULL REFERENCES studies(id),
  subject_id    INTEGER NOT NULL REFERENCES subjects(id),
  square_row    INTEGER NOT NULL,
  condition_order TEXT  NOT NULL,   -- JSON list of condition labels
  status        TEXT    NOT NULL DEFAULT 'active' CHECK (status IN ('active', 'cancelled')),
  assigned_at   TEXT    NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now'))
);
CREATE INDEX square_assignments_by_study ON square_assignments(study_id, status);
