#pragma once

// The simulated robot at the remote site, more real than the model the server
// predicts with: the drivetrain has play (backlash) between motor and wheel,
// the odometry counts motor turns with noise, a scale error and heading
// drift, and laser localization returns the true pose with noise, some time
// after it was measured. The motor side follows the shared drive model
// exactly, so a robot with none of these imperfections is exactly what the
// server's predictor simulates. Behind the agent core it is the driving
// implementation of robot_agent/robot_interface.hpp.

#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <random>
#include <string_view>

#include "robot_agent/robot_interface.hpp"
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
  std::chrono::nanoseconds control_period{std::chrono::milliseconds(5)};  // the local controller's
  std::chrono::nanoseconds localization_period{std::chrono::milliseconds(200)};
  // A localization is reported this long after its measurement (the scan matcher's time).
  std::chrono::nanoseconds localization_processing{std::chrono::milliseconds(150)};
};

// In a world, the robot's disc does not pass through things: a step that
// would touch one ends at the contact point, and the robot stops there (speed
// and turn rate zero, as if it had bumped into it). A contact after having
// been free (more than contact_release_m away from everything) counts as one
// collision.
class SimRobot final : public RobotInterface {
 public:
  static constexpr double contact_release_m = 0.005;
  static constexpr std::size_t pending_fix_limit = DriveReading::localization_limit;  // being "processed"

  // Throws leadtime::Error when the start (the origin) lies inside something
  // of the world, or a period is not positive.
  explicit SimRobot(const SimRobotParams& params);

  // The robot interface: each cycle runs the controller for control_period
  // under the command written; read() gives the odometry, the true pose and
  // the localizations whose processing has finished.
  [[nodiscard]] RobotKind kind() const noexcept override { return RobotKind::driving; }
  [[nodiscard]] bool simulated() const noexcept override { return true; }
  [[nodiscard]] std::chrono::nanoseconds cycle() const noexcept override { return params_.control_period; }
  void start_at(std::chrono::nanoseconds t) noexcept override { next_localization_ = t; }
  void write(std::chrono::nanoseconds t, const RobotCommand& command) noexcept override;
  void read(std::chrono::nanoseconds t, RobotState& state) noexcept override;
  void run_cycle(std::chrono::nanoseconds t) noexcept override;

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
  // Where the robot stood when it last ran into something, and what that was.
  [[nodiscard]] const PoseSample& last_contact() const noexcept { return last_contact_; }
  [[nodiscard]] std::string_view last_contact_with() const noexcept { return last_contact_with_; }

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
  std::string_view last_contact_with_ = "?";

  struct PendingFix {
    std::chrono::nanoseconds measured_at{0};
    std::chrono::nanoseconds ready_at{0};
    PoseSample pose;
  };
  drive::Command command_;  // the one written, for the next cycle
  std::chrono::nanoseconds next_localization_{0};
  std::array<PendingFix, pending_fix_limit> fixes_{};
  std::size_t fixes_size_ = 0;
};

}  // namespace leadtime::agent
