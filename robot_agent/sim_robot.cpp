#include "robot_agent/sim_robot.hpp"

#include <algorithm>

namespace leadtime::agent {

SimRobot::SimRobot(const SimRobotParams& params) : params_(params), rng_(params.seed) {}

double SimRobot::through_backlash(double& gap_m, double motor_travel_m) const noexcept {
  if (params_.backlash_m <= 0.0) return motor_travel_m;
  // The motor moves freely inside the play; the wheel moves only with the
  // part of the travel that pushes against either end of it.
  const double half = 0.5 * params_.backlash_m;
  const double moved = gap_m + motor_travel_m;
  const double inside = std::clamp(moved, -half, half);
  gap_m = inside;
  return moved - inside;
}

void SimRobot::step(const drive::Command& command, std::chrono::nanoseconds dt) noexcept {
  const drive::State before = motor_;
  motor_ = drive::step(params_.drive, motor_, command, dt);
  const double dt_s = std::chrono::duration<double>(dt).count();
  const double distance = 0.5 * (before.speed_mps + motor_.speed_mps) * dt_s;
  const double turn = 0.5 * (before.turn_rate_radps + motor_.turn_rate_radps) * dt_s;
  const double half_base = 0.5 * params_.wheel_base_m;
  const double motor_left = distance - turn * half_base;
  const double motor_right = distance + turn * half_base;

  const double wheel_left = through_backlash(gap_left_m_, motor_left);
  const double wheel_right = through_backlash(gap_right_m_, motor_right);
  if (params_.backlash_m <= 0.0) {
    drive::move_along_arc(truth_, distance, turn);  // bit-identical to the model
  } else {
    drive::move_along_arc(truth_, 0.5 * (wheel_left + wheel_right), (wheel_right - wheel_left) / params_.wheel_base_m);
  }
  truth_.speed_mps = motor_.speed_mps;
  truth_.turn_rate_radps = motor_.turn_rate_radps;

  // Encoders count motor turns: backlash, noise and a wrong wheel size all end up here.
  const double scale = 1.0 + params_.odometry_scale_error;
  const double counted_left = motor_left * scale * (1.0 + params_.odometry_noise * unit_(rng_));
  const double counted_right = motor_right * scale * (1.0 + params_.odometry_noise * unit_(rng_));
  if (params_.odometry_noise == 0.0 && params_.odometry_scale_error == 0.0 &&
      params_.odometry_heading_drift_radps == 0.0) {
    drive::move_along_arc(odometry_, distance, turn);
  } else {
    drive::move_along_arc(odometry_, 0.5 * (counted_left + counted_right),
                          (counted_right - counted_left) / params_.wheel_base_m +
                              params_.odometry_heading_drift_radps * dt_s);
  }
  odometry_.speed_mps = motor_.speed_mps * scale;
  odometry_.turn_rate_radps = motor_.turn_rate_radps;
}

PoseSample SimRobot::localize() noexcept {
  return PoseSample{truth_.x_m + params_.laser_noise_m * unit_(rng_), truth_.y_m + params_.laser_noise_m * unit_(rng_),
                    drive::wrap_angle(truth_.heading_rad + params_.laser_heading_noise_rad * unit_(rng_))};
}

}  // namespace leadtime::agent
