#include "shared/models/diff_drive.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace leadtime::drive {
namespace {

double approach(double current, double target, double max_change) noexcept {
  return current + std::clamp(target - current, -max_change, max_change);
}

// sin(x)/x, exact near zero too.
double sinc(double x) noexcept {
  return std::abs(x) < 1e-6 ? 1.0 - x * x / 6.0 : std::sin(x) / x;
}

}  // namespace

double wrap_angle(double angle_rad) noexcept {
  constexpr double two_pi = 2.0 * std::numbers::pi;
  double a = std::fmod(angle_rad + std::numbers::pi, two_pi);
  if (a <= 0.0) a += two_pi;
  return a - std::numbers::pi;
}

Target target_of(const Params& p, const Command& cmd) noexcept {
  if (cmd.mode == Command::Mode::spin) {
    return Target{0.0, std::clamp(cmd.turn_rate_radps, -p.max_turn_rate_radps, p.max_turn_rate_radps)};
  }
  const double kappa = std::clamp(cmd.curvature_per_m, -p.max_curvature_per_m, p.max_curvature_per_m);
  double v = std::clamp(cmd.speed_mps, -p.max_speed_mps, p.max_speed_mps);
  double omega = v * kappa;
  if (std::abs(omega) > p.max_turn_rate_radps) {
    v = std::copysign(p.max_turn_rate_radps / std::abs(kappa), v);
    omega = std::copysign(p.max_turn_rate_radps, omega);
  }
  return Target{v, omega};
}

State step(const Params& p, const State& s, const Command& cmd, std::chrono::duration<double> dt) noexcept {
  const double dt_s = dt.count();
  if (!(dt_s > 0.0)) return s;
  const Target target = target_of(p, cmd);
  State next = s;
  const bool braking = std::abs(target.speed_mps) < std::abs(s.speed_mps) || target.speed_mps * s.speed_mps < 0.0;
  next.speed_mps = approach(s.speed_mps, target.speed_mps, (braking ? p.brake_decel_mps2 : p.max_accel_mps2) * dt_s);
  // The turn rate follows the speed so the robot keeps to the commanded arc
  // while it speeds up or brakes (wheel speeds ramp in proportion).
  // Spinning, the robot turns only once it has stopped; until then it brakes
  // along the arc it was on.
  const bool spinning = cmd.mode == Command::Mode::spin && next.speed_mps == 0.0;
  const double kappa = cmd.mode == Command::Mode::spin
                           ? (std::abs(s.speed_mps) > 1e-9 ? s.turn_rate_radps / s.speed_mps : 0.0)
                           : std::clamp(cmd.curvature_per_m, -p.max_curvature_per_m, p.max_curvature_per_m);
  const double turn_rate_target =
      spinning ? target.turn_rate_radps
               : std::clamp(next.speed_mps * kappa, -p.max_turn_rate_radps, p.max_turn_rate_radps);
  next.turn_rate_radps = approach(s.turn_rate_radps, turn_rate_target, p.max_turn_accel_radps2 * dt_s);

  // Velocities change linearly within the step; move along the arc their
  // averages describe (exact for a constant-velocity step).
  move_along_arc(next, 0.5 * (s.speed_mps + next.speed_mps) * dt_s,
                 0.5 * (s.turn_rate_radps + next.turn_rate_radps) * dt_s);
  return next;
}

void move_along_arc(State& s, double distance_m, double turn_rad) noexcept {
  const double chord_heading = s.heading_rad + 0.5 * turn_rad;
  const double chord_m = distance_m * sinc(0.5 * turn_rad);
  s.x_m += chord_m * std::cos(chord_heading);
  s.y_m += chord_m * std::sin(chord_heading);
  s.heading_rad = wrap_angle(s.heading_rad + turn_rad);
}

}  // namespace leadtime::drive
