#pragma once

// The catching arm's controller (docs/catching.md; thesis §4.0.1, §4.1):
// what the remote site runs on the real (or simulated) arm, and what the
// server's predictor runs on its model of it τv ahead — the same code, so the
// model moves as the arm will.
//
// A command is one of three controls: a target for the can's base (the
// operator's, in the room frame, as thesis Fig. 4.9 bounds it), automatic catching (the catch point where
// the predicted ball trajectory crosses the catching window, chosen again on
// every ball estimate), or the home pose. Each becomes a joint goal by the
// closed-form inverse kinematics nearest the present pose, and the joints
// move to it on the fastest synchronised profile within their limits,
// re-planned every step so a new goal takes effect at once with no velocity
// jump. A target the arm cannot take keeps the last goal (and is counted).
//
// Everything after construction is noexcept and allocation-free.

#include <Eigen/Geometry>
#include <chrono>
#include <cstdint>
#include <optional>

#include "shared/models/arm_ik.hpp"
#include "shared/models/arm_kinematics.hpp"
#include "shared/models/ball_filter.hpp"
#include "shared/models/catch_point.hpp"
#include "shared/models/joint_trajectory.hpp"
#include "shared/world/world_map.hpp"

namespace leadtime::models {

// An arm model standing in the catching room.
struct ArmPlacement {
  const ArmGeometry* arm = nullptr;
  Eigen::Isometry3d room_T_base = Eigen::Isometry3d::Identity();
  // The can's axis under target control, in the base frame (unit): the map's approach-elevation
  // above +x, where the room's balls come from. Automatic control faces each ball instead.
  Eigen::Vector3d target_approach = Eigen::Vector3d::UnitX();
};

// From a map's `arm` line. Throws leadtime::Error naming the model when this
// build does not know it.
[[nodiscard]] ArmPlacement place_arm(const world::ArmMount& mount);

// The can's opening: its rim's centre and its axis (unit, pointing out of
// the opening), in the room frame.
struct CanPose {
  Eigen::Vector3d rim_centre_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();
};
[[nodiscard]] CanPose can_pose(const ArmPlacement& placement, const JointVector& q_rad) noexcept;

// The catching window in the arm's base frame: 60 × 60 cm across the plane
// of the can's opening at the home pose, centred on the opening's y and
// 5 cm below it (where the IK reaches all four corners with the can facing
// an incoming ball).
[[nodiscard]] CatchWindow rim_window(const ArmGeometry& arm) noexcept;

enum class ArmControl : std::uint8_t { target, automatic, home };

struct ArmControllerParams {
  JointLimits limits = powercube_limits();
  BallFilterParams ball;          // the flight model the catch point is predicted with
  std::optional<CatchWindow> window;  // base frame; default rim_window(arm)
  // A catch point less certain than this does not move the arm: the square
  // root of the trace of the ball's position covariance predicted to the
  // crossing (a track's first points, before its velocity is known, give
  // metres).
  double max_catch_sigma_m = 0.25;
};

struct ArmControllerCounters {
  std::uint64_t goals = 0;             // joint goals taken
  std::uint64_t refused_targets = 0;   // targets or catch points the IK could not take
  std::uint64_t uncertain_estimates = 0;  // automatic: estimates too uncertain to act on
};

class ArmController {
 public:
  // Validates the limits; the arm's structure must suit the IK (throws
  // leadtime::Error naming what differs).
  ArmController(const ArmPlacement& placement, const ArmControllerParams& params);

  // At the home pose, at rest, under home control.
  void reset() noexcept;
  // At `state`, holding it (target control) until a command.
  void reset(const JointState& state) noexcept;

  // A new command. `base_target_room_m` (the can's base) is used by
  // ArmControl::target only; the can then faces the placement's target
  // approach (the map's approach-elevation), turned with the arm's base.
  void command(ArmControl control, const Eigen::Vector3d& base_target_room_m) noexcept;
  // A ball estimate (room frame); automatic control re-plans from it.
  void on_ball_estimate(const BallEstimate& estimate_room) noexcept;
  // The throw is over: forget the catch point; automatic control waits at
  // the home pose for the next throw.
  void clear_catch() noexcept;
  // Commands stopped coming (the agent's arm watchdog): every joint brakes at
  // its acceleration limit and the arm holds where it comes to rest, under
  // target control, so no ball estimate moves it until the next command.
  // An automatic command after a stop sends it home to wait for the next ball.
  void stop() noexcept;
  // Moves the joints `dt` along the profile to the present goal.
  void step(std::chrono::duration<double> dt) noexcept;

  [[nodiscard]] const JointState& state() const noexcept { return state_; }
  [[nodiscard]] const JointVector& goal_rad() const noexcept { return goal_rad_; }
  [[nodiscard]] ArmControl control() const noexcept { return control_; }
  // Automatic control with a catch point: the catcher moves the arm.
  [[nodiscard]] bool assisted() const noexcept { return control_ == ArmControl::automatic && catch_point_.has_value(); }
  // The newest catch point (base frame), while automatic control has one.
  [[nodiscard]] const std::optional<CatchPoint>& catch_point() const noexcept { return catch_point_; }
  [[nodiscard]] CanPose can() const noexcept { return can_pose(placement_, state_.q_rad); }
  [[nodiscard]] const ArmPlacement& placement() const noexcept { return placement_; }
  [[nodiscard]] const CatchWindow& window() const noexcept { return window_; }
  [[nodiscard]] const ArmControllerCounters& counters() const noexcept { return counters_; }

 private:
  // Goal for the can's base at `base_target` (base frame) facing along `axis`.
  bool aim(const Eigen::Vector3d& base_target, const Eigen::Vector3d& axis) noexcept;
  // Goal for the operator's target: the can facing the placement's approach, or tilted less
  // about the same rim where it cannot.
  bool aim_steered(const Eigen::Vector3d& base_target) noexcept;

  ArmPlacement placement_;
  ArmControllerParams params_;
  CatchWindow window_;
  JointState state_;
  JointVector goal_rad_ = JointVector::Zero();
  ArmControl control_ = ArmControl::home;
  std::optional<CatchPoint> catch_point_;
  bool stopped_ = false;  // stop() left the arm where it braked; the next command moves it again
  ArmControllerCounters counters_;
};

}  // namespace leadtime::models
