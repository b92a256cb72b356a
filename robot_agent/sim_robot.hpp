#pragma once

// The simulated robot at the remote site, more real than the model the server
// predicts with: the drivetrain has play (backlash) between motor and wheel,
// the odometry counts motor turns with noise, a scale error and heading
// drift, and laser localization returns the true pose with noise. The motor
// side follows the shared drive model exactly, so a robot with none of these
// imperfections is exactly what the server's predictor simulates.

#include <chrono>
#include <cstdint>
#include <memory>
#include <random>

#include "shared/models/diff_drive.hpp"
#include "shared/world/collision_world.hpp"

namespace leadtime::agent {

// The defaults are the "default noise model": a robot like the thesis's
// Pioneer 2, a little worn, with a SICK-class laser localization.
struct SimRobotParams {
  drive::Params drive;
  double wheel_base_m = 0.33;
  double backlash_m = 0.001;               // motor travel lost when a wheel reverses [m at the rim]
  double odometry_noise = 0.01;            // relative standard deviation of each wheel's counted travel
  double odometry_scale_error = 0.005;     // counted / true travel − 1
  double odometry_heading_drift_radps = 0.002;
  double laser_noise_m = 0.02;             // per axis, standard deviation
  double laser_heading_noise_rad = 0.01;
  std::uint64_t seed = 1;
  // The room it drives in, grown by drive.radius_m; none: an endless empty floor.
  std::shared_ptr<const world::CollisionWorld> world;
};

struct PoseSample {
  double x_m = 0.0;
  double y_m = 0.0;
  double heading_rad = 0.0;
};

// In a world, the robot's disc does not pass through things: a step that
// would touch one ends at the contact point, and the robot stops there (speed
// and turn rate zero, as if it had bumped into it). A contact after having
// been free (more than contact_release_m away from everything) counts as one
// collision.
class SimRobot {
 public:
  static constexpr double contact_release_m = 0.005;

  // Throws leadtime::Error when the start (the origin) lies inside something of the world.
  explicit SimRobot(const SimRobotParams& params);

  // Runs the local controller and the mechanics for `dt` under `command`.
  void step(const drive::Command& command, std::chrono::nanoseconds dt) noexcept;

  // Where the robot really is (simulation only: the ground truth).
  [[nodiscard]] const drive::State& truth() const noexcept { return truth_; }
  // What its encoders say: the relative odometry it reports.
  [[nodiscard]] const drive::State& odometry() const noexcept { return odometry_; }
  // One laser localization: the true pose with noise.
  [[nodiscard]] PoseSample localize() noexcept;

  [[nodiscard]] std::uint32_t collisions() const noexcept { return collisions_; }
  [[nodiscard]] bool in_contact() const noexcept { return in_contact_; }
  // Where the robot stood when it last ran into something.
  [[nodiscard]] const PoseSample& last_contact() const noexcept { return last_contact_; }

 private:
  // The part of a step of `distance_m` turning `turn_rad` the robot can make
  // before touching something: 1 when free.
  [[nodiscard]] double free_fraction(double distance_m, double turn_rad) const noexcept;

  // Motor travel in, wheel travel out, through the play of one wheel.
  [[nodiscard]] double through_backlash(double& gap_m, double motor_travel_m) const noexcept;

  SimRobotParams params_;
  drive::State motor_;     // the controller's state: what the shared model computes
  drive::State truth_;     // pose from wheel travel, velocities from the motors
  drive::State odometry_;  // pose from counted motor travel
  double gap_left_m_ = 0.0;   // position of each motor within its play
  double gap_right_m_ = 0.0;
  std::mt19937_64 rng_;
  std::normal_distribution<double> unit_{0.0, 1.0};
  std::uint32_t collisions_ = 0;
  bool in_contact_ = false;
  PoseSample last_contact_;
};

}  // namespace leadtime::agent
