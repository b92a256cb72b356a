-- What a study session's and a trial's state says about the rest of its row,
-- checked by the database: the states and their moves are the tables of
-- server/experiments/study_states.hpp, and each move writes the times it
-- stands for (a start its start time, an end its end time and a trial's
-- outcome). So a scheduled session has neither start nor end, a cancelled
-- one never started, one under way has started and not ended, one completed
-- or aborted has both; a pending trial has no times and no outcome, a
-- running one has started and not ended, a completed one has both and its
-- outcome, an aborted or redone one has started (the server may have
-- stopped before it ended). The value lists are those of the enums there
-- (tests/unit/storage/migrations_test.cpp holds the two together).
--
-- SQLite cannot add a CHECK to a table: each table is rebuilt as its
-- documentation says (make the new one, copy, drop the old, rename), in the
-- migration's transaction with foreign keys off and every reference checked
-- before commit (server/storage/migrations.cpp). Columns, their order,
-- defaults, references, indexes, rows, ids and the id sequence stay.

CREATE TABLE study_sessions_rebuilt (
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
  ended_at      TEXT,
  CONSTRAINT study_session_started_as_its_state_says
    CHECK ((started_at IS NULL) = (state IN ('scheduled', 'cancelled'))),
  CONSTRAINT study_session_ended_as_its_state_says
    CHECK ((ended_at IS NULL) = (state IN ('scheduled', 'running', 'paused')))
);
INSERT INTO study_sessions_rebuilt(id, study_id, subject_id, state, square_row, condition_order, seed, session_id,
                                   created_at, started_at, ended_at)
  SELECT id, study_id, subject_id, state, square_row, condition_order, seed, session_id, created_at, started_at,
         ended_at FROM study_sessions;
DELETE FROM sqlite_sequence WHERE name = 'study_sessions_rebuilt';
INSERT INTO sqlite_sequence(name, seq) SELECT 'study_sessions_rebuilt', seq FROM sqlite_sequence WHERE name = 'study_sessions';
DROP TABLE study_sessions;
ALTER TABLE study_sessions_rebuilt RENAME TO study_sessions;
CREATE INDEX study_sessions_by_study ON study_sessions(study_id, state);

CREATE TABLE trials_rebuilt (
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
  outcome       TEXT,               -- JSON: caught, closest_m; or completion time and collisions
  session_id    INTEGER REFERENCES sessions(id),  -- the teleoperation session it ran in (0008)
  CONSTRAINT trial_started_as_its_state_says
    CHECK ((started_at_ns IS NULL) = (state = 'pending')),
  CONSTRAINT trial_ended_as_its_state_says
    CHECK (CASE state WHEN 'pending' THEN ended_at_ns IS NULL AND outcome IS NULL
                      WHEN 'running' THEN ended_at_ns IS NULL AND outcome IS NULL
                      WHEN 'completed' THEN ended_at_ns IS NOT NULL AND outcome IS NOT NULL
                      ELSE 1 END)
);
INSERT INTO trials_rebuilt(id, block_id, number, set_number, recorded, state, redo_of, started_at_ns, ended_at_ns,
                           outcome, session_id)
  SELECT id, block_id, number, set_number, recorded, state, redo_of, started_at_ns, ended_at_ns, outcome, session_id
  FROM trials;
DELETE FROM sqlite_sequence WHERE name = 'trials_rebuilt';
INSERT INTO sqlite_sequence(name, seq) SELECT 'trials_rebuilt', seq FROM sqlite_sequence WHERE name = 'trials';
DROP TABLE trials;
ALTER TABLE trials_rebuilt RENAME TO trials;
CREATE INDEX trials_by_block ON trials(block_id, number);
