-- A catching session's operator input, every target as received (console,
-- XR controller or haptic device): the can's base the operator asked for,
-- before the intent stage and the virtual walls, and the can's rim there
-- with the can as it stands at home (the point the intent detection and the
-- analyses compare with the ball's path). Server clock; room frame, metres.
CREATE TABLE arm_targets (
  session_id      INTEGER NOT NULL REFERENCES sessions(id),
  client_seq      INTEGER NOT NULL,
  received_at_ns  INTEGER NOT NULL,
  client_time_ms  REAL    NOT NULL,
  base_x_m        REAL    NOT NULL,
  base_y_m        REAL    NOT NULL,
  base_z_m        REAL    NOT NULL,
  rim_x_m         REAL    NOT NULL,
  rim_y_m         REAL    NOT NULL,
  rim_z_m         REAL    NOT NULL,
  source          TEXT    NOT NULL
);
CREATE INDEX arm_targets_by_session_time ON arm_targets(session_id, received_at_ns);
