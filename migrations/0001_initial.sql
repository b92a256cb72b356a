-- Driving sessions and everything recorded while they run.
-- Times are integers in nanoseconds since the Unix epoch; *_at_ns names whose
-- clock (server or agent) in the column comment.

CREATE TABLE sessions (
  id          INTEGER PRIMARY KEY AUTOINCREMENT,
  name        TEXT    NOT NULL,
  kind        TEXT    NOT NULL CHECK (kind IN ('driving')),
  agent       TEXT    NOT NULL,              -- HOST:PORT of the robot agent
  status      TEXT    NOT NULL CHECK (status IN ('active', 'ended')),
  virtual_delay_ms REAL NOT NULL,
  created_at  TEXT    NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now')),
  ended_at    TEXT
);

-- Commands sent to the agent (server clock; exec time in the robot's clock).
CREATE TABLE commands (
  session_id      INTEGER NOT NULL REFERENCES sessions(id),
  seq             INTEGER NOT NULL,
  issued_at_ns    INTEGER NOT NULL,
  exec_at_ns      INTEGER NOT NULL,
  speed_mps       REAL    NOT NULL,
  curvature_per_m REAL    NOT NULL,
  PRIMARY KEY (session_id, seq)
);

-- Odometry received from the agent (measured_at in the agent's clock,
-- received_at in the server's).
CREATE TABLE odometry (
  session_id      INTEGER NOT NULL REFERENCES sessions(id),
  seq             INTEGER NOT NULL,
  measured_at_ns  INTEGER NOT NULL,
  received_at_ns  INTEGER NOT NULL,
  x_m             REAL    NOT NULL,
  y_m             REAL    NOT NULL,
  heading_rad     REAL    NOT NULL,
  speed_mps       REAL    NOT NULL,
  turn_rate_radps REAL    NOT NULL,
  last_command_seq INTEGER NOT NULL
);
CREATE INDEX odometry_by_session_time ON odometry(session_id, measured_at_ns);

-- Operator input as received from the console (server clock).
CREATE TABLE operator_inputs (
  session_id      INTEGER NOT NULL REFERENCES sessions(id),
  client_seq      INTEGER NOT NULL,
  received_at_ns  INTEGER NOT NULL,
  client_time_ms  REAL    NOT NULL,
  speed_mps       REAL    NOT NULL,
  curvature_per_m REAL    NOT NULL,
  source          TEXT    NOT NULL
);
CREATE INDEX operator_inputs_by_session_time ON operator_inputs(session_id, received_at_ns);

-- Things that happened: link up/down, session start/end (server clock).
CREATE TABLE events (
  session_id  INTEGER NOT NULL REFERENCES sessions(id),
  at_ns       INTEGER NOT NULL,
  kind        TEXT    NOT NULL,
  detail      TEXT    NOT NULL DEFAULT ''
);
CREATE INDEX events_by_session_time ON events(session_id, at_ns);
