#include "shared/models/arm_controller.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "shared/core/error.hpp"

namespace leadtime::models {

ArmPlacement place_arm(const world::ArmMount& mount) {
  const ArmGeometry* arm = find_arm_model(mount.model);
  if (arm == nullptr) {
    throw Error("arm '" + mount.name + "': model '" + mount.model + "' is not one this build knows (" +
                std::string(known_arm_models()) + ")");
  }
  ArmPlacement p;
  p.arm = arm;
  p.room_T_base = Eigen::Translation3d(mount.pose.x_m, mount.pose.y_m, mount.base_height_m) *
                  Eigen::AngleAxisd(mount.pose.heading_rad, Eigen::Vector3d::UnitZ());
  const double elevation_rad = mount.approach_elevation_deg * std::numbers::pi / 180.0;
  p.target_approach = Eigen::Vector3d(std::cos(elevation_rad), 0.0, std::sin(elevation_rad));
  return p;
}

CanPose can_pose(const ArmPlacement& placement, const JointVector& q_rad) noexcept {
  const ArmFrames frames = forward_kinematics(*placement.arm, q_rad);
  const Eigen::Isometry3d room_T_tool = placement.room_T_base * frames[arm_joints];
  CanPose can;
  can.axis = room_T_tool.linear().col(2);
  can.rim_centre_m = room_T_tool.translation() + placement.arm->can_depth_m * can.axis;
  return can;
}

CatchWindow rim_window(const ArmGeometry& arm) noexcept {
  const ArmFrames home = forward_kinematics(arm, arm.home_rad);
  const Eigen::Vector3d axis = home[arm_joints].linear().col(2);
  const Eigen::Vector3d rim = home[arm_joints].translation() + arm.can_depth_m * axis;
  CatchWindow w;
  w.plane_x_m = rim.x();
  w.centre_y_m = rim.y();
  w.centre_z_m = rim.z() - 0.05;
  return w;
}

ArmController::ArmController(const ArmPlacement& placement, const ArmControllerParams& params)
    : placement_(placement), params_(params) {
  if (placement_.arm == nullptr) throw Error("arm controller: no arm model");
  require_ik_structure(*placement_.arm);
  require_valid(params_.limits);
  validate(params_.ball);
  // The flight is predicted in the base frame: gravity turns with it.
  params_.ball.ballistics.gravity_mps2 = placement_.room_T_base.linear().transpose() * params_.ball.ballistics.gravity_mps2;
  window_ = params_.window.value_or(rim_window(*placement_.arm));
  reset();
}

void ArmController::reset() noexcept {
  JointState home;
  home.q_rad = placement_.arm->home_rad;
  reset(home);
  control_ = ArmControl::home;
}

void ArmController::reset(const JointState& state) noexcept {
  state_ = state;
  goal_rad_ = state.q_rad;  // holds it until a command
  control_ = ArmControl::target;
  catch_point_.reset();
  stopped_ = false;
}

bool ArmController::aim(const Eigen::Vector3d& base_target, const Eigen::Vector3d& axis) noexcept {
  IkResult ik = solve_ik(*placement_.arm, base_target, axis, state_.q_rad);
  if (ik.status != IkStatus::ok) {
    // The can squarer to the room is often reachable where the tilted one is not.
    ik = solve_ik(*placement_.arm, base_target, default_approach(), state_.q_rad);
  }
  if (ik.status != IkStatus::ok) {
    ++counters_.refused_targets;
    return false;
  }
  goal_rad_ = ik.q_rad;
  ++counters_.goals;
  return true;
}

bool ArmController::aim_steered(const Eigen::Vector3d& base_target) noexcept {
  // Where the tilted can cannot go (the window's far upper corner), the rim stays where the
  // operator put it and the can tilts less: 2/3, 1/3 of the elevation, then none.
  const Eigen::Vector3d& tilted = placement_.target_approach;
  const Eigen::Vector3d rim = base_target + placement_.arm->can_depth_m * tilted;
  const double elevation = std::asin(std::clamp(tilted.z(), -1.0, 1.0));
  const double heading = std::atan2(tilted.y(), tilted.x());
  for (const double share : {1.0, 2.0 / 3.0, 1.0 / 3.0, 0.0}) {
    const double e = share * elevation;
    const Eigen::Vector3d axis(std::cos(e) * std::cos(heading), std::cos(e) * std::sin(heading), std::sin(e));
    const IkResult ik = solve_ik(*placement_.arm, rim - placement_.arm->can_depth_m * axis, axis, state_.q_rad);
    if (ik.status == IkStatus::ok) {
      goal_rad_ = ik.q_rad;
      ++counters_.goals;
      return true;
    }
    if (elevation == 0.0) break;
  }
  ++counters_.refused_targets;
  return false;
}

void ArmController::command(ArmControl control, const Eigen::Vector3d& base_target_room_m) noexcept {
  if (control != ArmControl::automatic) catch_point_.reset();
  const bool stopped = stopped_;
  stopped_ = false;
  control_ = control;
  switch (control) {
    case ArmControl::home:
      goal_rad_ = placement_.arm->home_rad;
      break;
    case ArmControl::target:
      if (base_target_room_m.allFinite()) {
        aim_steered(placement_.room_T_base.inverse() * base_target_room_m);
      } else {
        ++counters_.refused_targets;
      }
      break;
    case ArmControl::automatic:
      // The next ball estimate sets the goal. Until then a taken-over arm
      // keeps the operator's; one a stop left where it braked waits at home.
      if (stopped) goal_rad_ = placement_.arm->home_rad;
      break;
  }
}

void ArmController::on_ball_estimate(const BallEstimate& estimate_room) noexcept {
  if (control_ != ArmControl::automatic || !estimate_room.valid) return;
  // Into the base frame.
  const Eigen::Matrix3d r = placement_.room_T_base.linear().transpose();
  BallEstimate e = estimate_room;
  e.state.position_m = placement_.room_T_base.inverse() * estimate_room.state.position_m;
  e.state.velocity_mps = r * estimate_room.state.velocity_mps;
  Eigen::Matrix<double, 6, 6> rr = Eigen::Matrix<double, 6, 6>::Zero();
  rr.topLeftCorner<3, 3>() = r;
  rr.bottomRightCorner<3, 3>() = r;
  e.covariance = rr * estimate_room.covariance * rr.transpose();

  const std::optional<CatchPoint> point = choose_catch_point(params_.ball, window_, e);
  if (!point) return;
  const auto to_go = std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(point->time_to_go_s));
  const BallEstimate there = predict_ball(params_.ball, e, e.time + to_go);
  const double sigma = std::sqrt(there.covariance.topLeftCorner<3, 3>().trace());
  if (!std::isfinite(sigma) || sigma > params_.max_catch_sigma_m) {
    ++counters_.uncertain_estimates;
    return;
  }
  const Eigen::Vector3d axis = approach_facing(point->ball_velocity_mps);
  const Eigen::Vector3d base_target = point->position_m - placement_.arm->can_depth_m * axis;
  if (aim(base_target, axis)) catch_point_ = point;
}

void ArmController::clear_catch() noexcept {
  catch_point_.reset();
  if (control_ == ArmControl::automatic) goal_rad_ = placement_.arm->home_rad;
}

void ArmController::stop() noexcept {
  catch_point_.reset();
  control_ = ArmControl::target;
  goal_rad_ = stopping_point(params_.limits, state_);
  stopped_ = true;
}

void ArmController::step(std::chrono::duration<double> dt) noexcept {
  if (const auto next = models::step(params_.limits, state_, goal_rad_, dt)) state_ = *next;
}

}  // namespace leadtime::models
