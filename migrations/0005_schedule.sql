-- The scheduler (docs/protocols.md, thesis §4.6): a study session is one
-- subject's run of the protocol, its conditions in the order of a balanced
-- Latin square row; it is cut into blocks (one per condition, and a
-- familiarisation block first when the protocol has one) and trials (one
-- throw or one course run), planned when the session is scheduled.
-- Trials are never deleted: a redone trial is kept, marked, and a new one
-- takes its place.

CREATE TABLE study_sessions (
  id            INTEGER PRIMARY KEY AUTOINCREMENT,
  study_id      INTEGER NOT NULL REFERENCES studies(id),
  subject_id    INTEGER NOT NULL REFERENCES subjects(id),
  state         TEXT    NOT NULL DEFAULT 'scheduled'
                CHECK (state IN ('scheduled', 'running', 'paused', 'completed', 'aborted', 'cancelled')),
  square_row    INTEGER NOT NULL,
  condition_order TEXT  NOT NULL,   -- JSON list of condition labels, in the order run
  seed          INTEGER NOT NULL,   -- the study's seed and the subject's row, for this session's random choices
  session_id    INTEGER REFERENCES sessions(id),  -- the teleoperation session it ran in, once started
  created_at    TEXT    NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now')),
  started_at    TEXT,
  ended_at      TEXT
);
CREATE INDEX study_sessions_by_study ON study_sessions(study_id, state);

CREATE TABLE blocks (
  id            INTEGER PRIMARY KEY AUTOINCREMENT,
  study_session_id INTEGER NOT NULL REFERENCES study_sessions(id),
  position      INTEGER NOT NULL,   -- 0, 1, … in the order run
  kind          TEXT    NOT NULL CHECK (kind IN ('familiarisation', 'condition')),
  condition     TEXT    NOT NULL,   -- its label: system, or system/interface
  system        TEXT    NOT NULL,
  interface     TEXT    NOT NULL,
  UNIQUE (study_session_id, position)
);

CREATE TABLE trials (
  id            INTEGER PRIMARY KEY AUTOINCREMENT,
  block_id      INTEGER NOT NULL REFERENCES blocks(id),
  number        INTEGER NOT NULL,   -- 1, 2, … within the block, in the order run
  set_number    INTEGER NOT NULL,   -- 0: practice; 1, 2, …: the recorded sets
  recorded      INTEGER NOT NULL CHECK (recorded IN (0, 1)),
  state         TEXT    NOT NULL DEFAULT 'pending'
                CHECK (state IN ('pending', 'running', 'completed', 'aborted', 'redone')),
  redo_of       INTEGER REFERENCES trials(id),
  started_at_ns INTEGER,
  ended_at_ns   INTEGER,
  outcome       TEXT                -- JSON: caught, closest_m; or completion time and collisions
);
CREATE INDEX trials_by_block ON trials(block_id, number);

CREATE TABLE notes (
  id            INTEGER PRIMARY KEY AUTOINCREMENT,
  study_session_id INTEGER NOT NULL REFERENCES study_sessions(id),
  trial_id      INTEGER REFERENCES trials(id),
  written_at    TEXT    NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now')),
  text          TEXT    NOT NULL
);
