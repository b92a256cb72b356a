-- What the predictive link measures besides odometry: laser localization
-- fixes, the simulated robot's true pose (evaluation only), and every clock
-- sync exchange. Times are integer nanoseconds since the Unix epoch.

-- Absolute fixes from laser localization (measured_at in the agent's clock).
CREATE TABLE localizations (
  session_id      INTEGER NOT NULL REFERENCES sessions(id),
  seq             INTEGER NOT NULL,
  measured_at_ns  INTEGER NOT NULL,
  received_at_ns  INTEGER NOT NULL,
  x_m             REAL    NOT NULL,
  y_m             REAL    NOT NULL,
  heading_rad     REAL    NOT NULL
);
CREATE INDEX localizations_by_session_time ON localizations(session_id, measured_at_ns);

-- SIMULATION ONLY: where the simulated robot truly was (agent clock). Used to
-- measure the prediction, never to control anything.
CREATE TABLE ground_truth (
  session_id      INTEGER NOT NULL REFERENCES sessions(id),
  measured_at_ns  INTEGER NOT NULL,
  x_m             REAL    NOT NULL,
  y_m             REAL    NOT NULL,
  heading_rad     REAL    NOT NULL
);
CREATE INDEX ground_truth_by_session_time ON ground_truth(session_id, measured_at_ns);

-- Clock sync exchanges: t1 and t4 in the server's clock, t2 and t3 in the agent's.
CREATE TABLE time_exchanges (
  session_id          INTEGER NOT NULL REFERENCES sessions(id),
  request_sent_ns     INTEGER NOT NULL,
  request_received_ns INTEGER NOT NULL,
  reply_sent_ns       INTEGER NOT NULL,
  reply_received_ns   INTEGER NOT NULL
);
CREATE INDEX time_exchanges_by_session_time ON time_exchanges(session_id, request_sent_ns);
