#pragma once

// Differential-drive robot under its local speed/turn-rate controller (thesis
// §3.4.3): commands are speed and path curvature (v, κ); the controller ramps
// the speed within its acceleration limit and sets the turn rate ω = vκ of the
// present speed (within the turn-rate and turn-acceleration limits), so the
// robot stays on the commanded arc while speeding up and braking.
// The agent's simulated robot and the server's predictor both step this model.

#include <chrono>

namespace leadtime::drive {

struct Params {
  double max_speed_mps = 1.5;
  double max_accel_mps2 = 1.0;    // speeding up
  double brake_decel_mps2 = 1.0;  // slowing down (and the watchdog's stop)
  double max_turn_rate_radps = 2.5;
  double max_turn_accel_radps2 = 4.0;
  double max_curvature_per_m = 5.0;
  double radius_m = 0.25;  // the robot as a disc, for collisions with the world map (a Pioneer 2 is ~0.25 m)
};

// A motion along an arc of constant curvature, or (spin, §3.5) a turn on the
// spot: the robot first brakes to a stop along its arc, then turns at
// `turn_rate_radps`. `curvature_per_m` and `speed_mps` are unused in spin.
struct Command {
  enum class Mode : unsigned char { arc = 0, spin = 1 };
  double speed_mps = 0.0;
  double curvature_per_m = 0.0;  // positive turns left
  Mode mode = Mode::arc;
  double turn_rate_radps = 0.0;  // spin only; positive turns left
};

// World frame: x forward at heading 0, y to the left, heading counter-clockwise.
struct State {
  double x_m = 0.0;
  double y_m = 0.0;
  double heading_rad = 0.0;  // in (−π, π]
  double speed_mps = 0.0;
  double turn_rate_radps = 0.0;
};

// The (v, ω) the controller aims for under `cmd`: speed and curvature clamped
// to the robot's limits; where vκ exceeds the turn-rate limit the speed is
// reduced so the commanded path curvature is kept.
struct Target {
  double speed_mps = 0.0;
  double turn_rate_radps = 0.0;
};
[[nodiscard]] Target target_of(const Params& p, const Command& cmd) noexcept;

// Moves the pose of `s` along an arc of `distance_m` turning `turn_rad`
// (exact for a constant-curvature arc); velocities are left alone.
void move_along_arc(State& s, double distance_m, double turn_rad) noexcept;

// Advances `s` by `dt` under `cmd`.
[[nodiscard]] State step(const Params& p, const State& s, const Command& cmd,
                         std::chrono::duration<double> dt) noexcept;

// Wraps an angle into (−π, π].
[[nodiscard]] double wrap_angle(double angle_rad) noexcept;

}  // namespace leadtime::drive
