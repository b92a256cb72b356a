#include "robot_agent/sim_robot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "shared/core/error.hpp"
#include "shared/world/arc_contact.hpp"

namespace leadtime::agent {

SimRobot::SimRobot(const SimRobotParams& params) : params_(params), rng_(params.seed) {
  using std::chrono::nanoseconds;
  if (params_.control_period <= nanoseconds{0}) throw Error("simulated robot: control_period must be positive");
  if (params_.localization_period <= nanoseconds{0}) {
    throw Error("simulated robot: localization_period must be positive");
  }
  if (params_.world && world::disc_collides(*params_.world, truth_.x_m, truth_.y_m)) {
    char radius[32];
    std::snprintf(radius, sizeof radius, "%.3g", params_.world->robot_radius_m());
    throw Error("the simulated robot starts at (0, 0), inside '" +
                std::string(world::nearest_thing(*params_.world, truth_.x_m, truth_.y_m)) +
                "' of the world map: the origin must be free for a robot of radius " + radius + " m");
  }
}

double SimRobot::free_fraction(double distance_m, double turn_rad) const noexcept {
  if (!params_.world || distance_m == 0.0) return 1.0;  // turning on the spot, the disc sweeps nothing
  const double length = std::abs(distance_m);
  const world::Pose2 at{truth_.x_m, truth_.y_m, truth_.heading_rad};
  const double free =
      world::first_contact_distance(*params_.world, at, turn_rad / distance_m, distance_m > 0.0 ? 1.0 : -1.0, length);
  if (free < length) return free / length;
  // A start that only just touches something and a path that grazes into it: stay put.
  drive::State end = truth_;
  drive::move_along_arc(end, distance_m, turn_rad);
  return world::disc_collides(*params_.world, end.x_m, end.y_m) ? 0.0 : 1.0;
}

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
  // Bit-identical to the model without backlash.
  const double truth_distance = params_.backlash_m <= 0.0 ? distance : 0.5 * (wheel_left + wheel_right);
  const double truth_turn = params_.backlash_m <= 0.0 ? turn : (wheel_right - wheel_left) / params_.wheel_base_m;
  // Into something: the robot gets as far as the contact and stops dead there.
  const double fraction = free_fraction(truth_distance, truth_turn);
  if (fraction < 1.0) {
    drive::move_along_arc(truth_, fraction * truth_distance, fraction * truth_turn);
    motor_.speed_mps = 0.0;
    motor_.turn_rate_radps = 0.0;
    if (!in_contact_) {
      ++collisions_;
      last_contact_ = {truth_.x_m, truth_.y_m, truth_.heading_rad};
      last_contact_with_ = world::nearest_thing(*params_.world, truth_.x_m, truth_.y_m);
    }
    in_contact_ = true;
  } else {
    drive::move_along_arc(truth_, truth_distance, truth_turn);
    if (in_contact_ && world::clearance_m(*params_.world, truth_.x_m, truth_.y_m) > contact_release_m) {
      in_contact_ = false;
    }
  }
  truth_.speed_mps = motor_.speed_mps;
  truth_.turn_rate_radps = motor_.turn_rate_radps;

  // Encoders count motor turns: backlash, noise and a wrong wheel size all end up here.
  const double scale = 1.0 + params_.odometry_scale_error;
  // Blocked, the motors stall too: they turn only as far as the wheels got.
  const double counted_left = fraction * motor_left * scale * (1.0 + params_.odometry_noise * unit_(rng_));
  const double counted_right = fraction * motor_right * scale * (1.0 + params_.odometry_noise * unit_(rng_));
  if (params_.odometry_noise == 0.0 && params_.odometry_scale_error == 0.0 &&
      params_.odometry_heading_drift_radps == 0.0) {
    drive::move_along_arc(odometry_, fraction * distance, fraction * turn);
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

void SimRobot::write(std::chrono::nanoseconds, const RobotCommand& command) noexcept {
  command_ = command.drive.command;
}

void SimRobot::read(std::chrono::nanoseconds t, RobotState& state) noexcept {
  DriveReading& d = state.drive;
  d.odometry = odometry_;
  d.truth = truth_;
  d.collisions = collisions_;
  d.last_contact = last_contact_;
  d.last_contact_with = last_contact_with_;
  if (t >= next_localization_) {
    next_localization_ += params_.localization_period;
    if (fixes_size_ < pending_fix_limit) fixes_[fixes_size_++] = {t, t + params_.localization_processing, localize()};
  }
  // Localizations finish their processing in the order they started.
  std::size_t done = 0;
  while (done < fixes_size_ && fixes_[done].ready_at <= t) {
    d.localizations[done] = {fixes_[done].measured_at, fixes_[done].pose};
    ++done;
  }
  d.localization_count = done;
  if (done > 0) {
    std::copy(fixes_.begin() + static_cast<std::ptrdiff_t>(done),
              fixes_.begin() + static_cast<std::ptrdiff_t>(fixes_size_), fixes_.begin());
    fixes_size_ -= done;
  }
}

void SimRobot::run_cycle(std::chrono::nanoseconds) noexcept {
  step(command_, params_.control_period);
}

}  // namespace leadtime::agent
