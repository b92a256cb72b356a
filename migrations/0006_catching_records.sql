-- A catching session's streams, every sample (docs/protocols.md: every
-- stream at full rate): the arm commands sent (50 Hz), the arm states and
-- ball estimates received (50 Hz each). Times are integer nanoseconds since
-- the Unix epoch; positions in metres in the catching room's frame.

-- Arm commands (issued: server clock; exec: the agent's clock).
CREATE TABLE arm_commands (
  session_id    INTEGER NOT NULL REFERENCES sessions(id),
  seq           INTEGER NOT NULL,
  issued_at_ns  INTEGER NOT NULL,
  exec_at_ns    INTEGER NOT NULL,
  mode          TEXT    NOT NULL CHECK (mode IN ('operator_target', 'automatic', 'home')),
  target_x_m    REAL    NOT NULL,   -- the can's base, bounded by the virtual walls (operator_target only)
  target_y_m    REAL    NOT NULL,
  target_z_m    REAL    NOT NULL,
  PRIMARY KEY (session_id, seq)
);

-- The arm as measured (measured: agent clock; received: server clock), with
-- the newest finished throw it reported.
CREATE TABLE arm_states (
  session_id      INTEGER NOT NULL REFERENCES sessions(id),
  measured_at_ns  INTEGER NOT NULL,
  received_at_ns  INTEGER NOT NULL,
  q1_rad REAL NOT NULL, q2_rad REAL NOT NULL, q3_rad REAL NOT NULL,
  q4_rad REAL NOT NULL, q5_rad REAL NOT NULL, q6_rad REAL NOT NULL,
  qd1_radps REAL NOT NULL, qd2_radps REAL NOT NULL, qd3_radps REAL NOT NULL,
  qd4_radps REAL NOT NULL, qd5_radps REAL NOT NULL, qd6_radps REAL NOT NULL,
  last_command_seq INTEGER NOT NULL,
  assisted        INTEGER NOT NULL CHECK (assisted IN (0, 1)),
  throws_fired    INTEGER NOT NULL,
  last_throw_number INTEGER NOT NULL,
  last_verdict    TEXT    NOT NULL CHECK (last_verdict IN ('none', 'caught', 'missed')),
  last_closest_m  REAL    NOT NULL
);
CREATE INDEX arm_states_by_session_time ON arm_states(session_id, measured_at_ns);

-- The ball EKF's estimates as the agent sent them (estimate: agent clock;
-- received: server clock): position, velocity and the upper triangle of the
-- 6×6 covariance [position; velocity], row by row (cov_ij, i ≤ j).
CREATE TABLE ball_estimates (
  session_id      INTEGER NOT NULL REFERENCES sessions(id),
  estimate_at_ns  INTEGER NOT NULL,
  received_at_ns  INTEGER NOT NULL,
  throw_number    INTEGER NOT NULL,
  valid           INTEGER NOT NULL CHECK (valid IN (0, 1)),
  in_flight       INTEGER NOT NULL CHECK (in_flight IN (0, 1)),
  x_m REAL NOT NULL, y_m REAL NOT NULL, z_m REAL NOT NULL,
  vx_mps REAL NOT NULL, vy_mps REAL NOT NULL, vz_mps REAL NOT NULL,
  cov_11 REAL NOT NULL, cov_12 REAL NOT NULL, cov_13 REAL NOT NULL, cov_14 REAL NOT NULL, cov_15 REAL NOT NULL, cov_16 REAL NOT NULL,
  cov_22 REAL NOT NULL, cov_23 REAL NOT NULL, cov_24 REAL NOT NULL, cov_25 REAL NOT NULL, cov_26 REAL NOT NULL,
  cov_33 REAL NOT NULL, cov_34 REAL NOT NULL, cov_35 REAL NOT NULL, cov_36 REAL NOT NULL,
  cov_44 REAL NOT NULL, cov_45 REAL NOT NULL, cov_46 REAL NOT NULL,
  cov_55 REAL NOT NULL, cov_56 REAL NOT NULL,
  cov_66 REAL NOT NULL
);
CREATE INDEX ball_estimates_by_session_time ON ball_estimates(session_id, estimate_at_ns);
