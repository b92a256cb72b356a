-- Haptics: commands may turn on the spot (mode 'spin', at turn_rate_radps);
-- the simulated robot counts its collisions; and every haptic cycle while a
-- bridge is connected is kept: the device, the server's virtual handle, the
-- forces on it and the command it gave. Times are integer nanoseconds since
-- the Unix epoch (server clock); positions in metres in device coordinates
-- (x right, y away from the operator, z up), forces in newtons.

ALTER TABLE commands ADD COLUMN mode TEXT NOT NULL DEFAULT 'arc' CHECK (mode IN ('arc', 'spin'));
ALTER TABLE commands ADD COLUMN turn_rate_radps REAL NOT NULL DEFAULT 0;

-- SIMULATION ONLY: contacts so far, as the simulated robot counts them.
ALTER TABLE ground_truth ADD COLUMN collisions INTEGER;

CREATE TABLE haptic_samples (
  session_id        INTEGER NOT NULL REFERENCES sessions(id),
  at_ns             INTEGER NOT NULL,
  device_seq        INTEGER NOT NULL,
  device_x_m        REAL    NOT NULL,
  device_y_m        REAL    NOT NULL,
  device_z_m        REAL    NOT NULL,
  device_vx_mps     REAL    NOT NULL,
  device_vy_mps     REAL    NOT NULL,
  device_vz_mps     REAL    NOT NULL,
  buttons           INTEGER NOT NULL,
  engaged           INTEGER NOT NULL CHECK (engaged IN (0, 1)),
  rotate_mode       INTEGER NOT NULL CHECK (rotate_mode IN (0, 1)),
  handle_x_m        REAL    NOT NULL,
  handle_y_m        REAL    NOT NULL,
  handle_z_m        REAL    NOT NULL,
  environment_fx_n  REAL    NOT NULL,
  environment_fy_n  REAL    NOT NULL,
  environment_fz_n  REAL    NOT NULL,
  coupling_fx_n     REAL    NOT NULL,
  coupling_fy_n     REAL    NOT NULL,
  coupling_fz_n     REAL    NOT NULL,
  obstacle_fx_n     REAL    NOT NULL,
  obstacle_fy_n     REAL    NOT NULL,
  collision_points  INTEGER NOT NULL,
  mode              TEXT    NOT NULL CHECK (mode IN ('arc', 'spin')),
  speed_mps         REAL    NOT NULL,
  curvature_per_m   REAL    NOT NULL,
  turn_rate_radps   REAL    NOT NULL
);
CREATE INDEX haptic_samples_by_session_time ON haptic_samples(session_id, at_ns);
