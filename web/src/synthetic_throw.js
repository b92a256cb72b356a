// A synthetic throw in the shape of a state frame's `catching` block
// (docs/console-frames.md), for the console's tests and its benchmark page:
// a drag-free throw from the launcher of shared/data/maps/catching.map towards the arm,
// its projected trajectory sampled every 20 ms to the can's plane with a 2σ
// funnel that widens with the look-ahead. Made up, not measured: the
// catching server sends the real thing. Plain functions without imports, so
// a test can also inject this file's text into a page.

export const GRAVITY_MPS2 = 9.81;
export const LAUNCH = { position_m: [4.7, 0, 1.15], velocity_mps: [-5.2, -0.122, 4.32] };
export const ARRIVAL_X_M = 0.45; // the can's plane at home (shared/models/arm_kinematics.cpp)
export const SAMPLE_DT_S = 0.02;
export const SIGMA2_START_M = 0.01; // 2σ across the path at zero look-ahead
export const SIGMA2_GROWTH_M_PER_S = 0.2; // and how fast it widens
export const HOME_RAD = [0, Math.PI / 2, Math.PI, 0, 0, 0];

function ballAt(t_s) {
  const [x, y, z] = LAUNCH.position_m;
  const [vx, vy, vz] = LAUNCH.velocity_mps;
  return {
    position_m: [x + vx * t_s, y + vy * t_s, z + vz * t_s - 0.5 * GRAVITY_MPS2 * t_s * t_s],
    velocity_mps: [vx, vy, vz - GRAVITY_MPS2 * t_s],
  };
}

export const FLIGHT_S = (ARRIVAL_X_M - LAUNCH.position_m[0]) / LAUNCH.velocity_mps[0];

function unit(v) {
  const n = Math.hypot(...v);
  return v.map((c) => c / n);
}

function cross(a, b) {
  return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
}

// The trajectory from flight time t_s to the arm's plane. The ellipse's
// first axis is horizontal, square to the flight; the second completes the frame.
export function trajectoryFrom(t_s) {
  const samples = [];
  for (let ahead = 0; t_s + ahead <= FLIGHT_S + 1e-9; ahead += SAMPLE_DT_S) {
    const { position_m, velocity_mps } = ballAt(t_s + ahead);
    const direction = unit(velocity_mps);
    const axisA = unit(cross([0, 0, 1], direction));
    const axisB = cross(direction, axisA);
    const a = SIGMA2_START_M + SIGMA2_GROWTH_M_PER_S * ahead;
    samples.push({ t_s: ahead, centre_m: position_m, direction, ellipse: { semi_axes_m: [a, 0.7 * a], axis_a: axisA, axis_b: axisB } });
    if (samples.length === 200) break;
  }
  return samples;
}

// The catching block at flight time t_s (negative: before the throw; past
// FLIGHT_S: after it, with the result). throwNumber counts throws;
// noTrajectory leaves the trajectory out (null) while the ball flies.
export function catchingBlock(t_s, { throwNumber = 1, assisted = false, informed = true, caught = true, joints_rad = HOME_RAD, noTrajectory = false } = {}) {
  const inFlight = t_s >= 0 && t_s < FLIGHT_S;
  let ball = null;
  if (inFlight) ball = { ...ballAt(t_s), in_flight: true, throw_number: throwNumber, radius_m: 0.035 };
  else if (t_s < 0) ball = { position_m: LAUNCH.position_m, velocity_mps: [0, 0, 0], in_flight: false, throw_number: Math.max(0, throwNumber - 1), radius_m: 0.035 };
  return {
    arm: { joints_rad, assisted },
    informed,
    ball,
    trajectory: inFlight && !noTrajectory ? trajectoryFrom(t_s) : null,
    last_throw: t_s >= FLIGHT_S ? { throw_number: throwNumber, caught, closest_m: caught ? 0.01 : 0.12 } : null,
  };
}
