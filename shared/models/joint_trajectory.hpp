#pragma once

// Minimum-time joint motions of the catching arm to a goal pose, within each
// joint's velocity and acceleration limits, all joints arriving together at
// rest (thesis §4.0.1: the arm crosses its 60×60 cm catching window in under
// 0.5 s, standstill to standstill).
//
// Each joint moves in up to three phases of constant acceleration: a ramp at
// full acceleration from its present velocity to a cruise velocity, the
// cruise, and a ramp at full acceleration down to rest at the goal. The
// slowest joint takes its minimum time (bang–bang, or bang–cruise–bang at its
// velocity limit); every other joint is given the same duration by choosing
// its cruise velocity, so all arrive at once. The start may be moving — the
// autonomous catcher re-plans mid-motion — so velocity stays continuous
// across a re-plan (acceleration may jump: the limits are second order).
//
// Planning, sampling and `step` are pure, noexcept and allocation-free.

#include <array>
#include <chrono>
#include <optional>

#include "shared/models/arm_ik.hpp"
#include "shared/models/arm_kinematics.hpp"

namespace leadtime::models {

struct JointLimits {
  JointVector velocity_radps = JointVector::Zero();
  JointVector acceleration_radps2 = JointVector::Zero();
};

// The catching arm's PowerCube-like limits (values and reasons in the .cpp).
[[nodiscard]] JointLimits powercube_limits() noexcept;

// Throws leadtime::Error naming the joint and field of a non-finite or
// non-positive limit, at set-up.
void require_valid(const JointLimits& limits);

struct JointState {
  JointVector q_rad = JointVector::Zero();
  JointVector qd_radps = JointVector::Zero();
  JointVector qdd_radps2 = JointVector::Zero();
};

// One joint's three phases (durations ≥ 0; accelerations are ±the limit or 0).
struct JointProfile {
  double start_rad = 0.0;
  double start_radps = 0.0;
  double ramp_up_radps2 = 0.0;
  double ramp_up_s = 0.0;
  double cruise_radps = 0.0;
  double cruise_s = 0.0;
  double ramp_down_radps2 = 0.0;
  double ramp_down_s = 0.0;
  double goal_rad = 0.0;
  double cruise_start_rad = 0.0;     // where the cruise begins
  double ramp_down_start_rad = 0.0;  // and ends

  [[nodiscard]] double duration_s() const noexcept { return ramp_up_s + cruise_s + ramp_down_s; }
};

struct JointSample {
  double q_rad = 0.0;
  double qd_radps = 0.0;
  double qdd_radps2 = 0.0;
};

// Position, velocity and acceleration `t_s` after the profile's start: the
// start before it, at rest at the goal after its end.
[[nodiscard]] JointSample sample(const JointProfile& profile, double t_s) noexcept;

// The shortest time for one joint to move `distance_rad` from
// `start_radps` and stop, within `max_radps` and `max_radps2` (a start faster
// than the limit first slows to it).
[[nodiscard]] double minimum_time_s(double distance_rad, double start_radps, double max_radps,
                                    double max_radps2) noexcept;

// One joint's profile from (start_rad, start_radps) to rest at `goal_rad`
// taking `duration_s` (≥ its minimum time; a shorter one gets the fastest
// profile there is, ending late).
[[nodiscard]] JointProfile profile_of_duration(double start_rad, double start_radps, double goal_rad, double duration_s,
                                               double max_radps, double max_radps2) noexcept;

// All six joints, synchronised: every profile lasts `duration_s`.
struct JointTrajectory {
  std::array<JointProfile, arm_joints> joints{};
  double duration_s = 0.0;

  [[nodiscard]] std::chrono::duration<double> duration() const noexcept {
    return std::chrono::duration<double>(duration_s);
  }
  // The start before 0, exactly at rest at the goal from duration() on.
  [[nodiscard]] JointState sample(std::chrono::duration<double> t) const noexcept;
  [[nodiscard]] JointVector goal_rad() const noexcept;
};

// The fastest synchronised motion from `start` to rest at `goal_rad`;
// nullopt for a non-finite start or goal.
[[nodiscard]] std::optional<JointTrajectory> plan_joint_trajectory(const JointLimits& limits, const JointState& start,
                                                                   const JointVector& goal_rad) noexcept;

// Where each joint would stop braking at its limit from `state`.
[[nodiscard]] JointVector stopping_point(const JointLimits& limits, const JointState& state) noexcept;

// The joint motion that takes the can's base to `base_target_m` with its axis
// along `approach`: the inverse kinematics solution nearest the present pose,
// then the fastest synchronised trajectory there. A refused target (status
// not ok) gets the braking trajectory to `stopping_point` instead, unless the
// input itself was not finite (then the trajectory is empty: at rest at 0).
struct CanMove {
  IkStatus status = IkStatus::invalid_input;
  IkBranch branch;
  JointTrajectory trajectory;
};
[[nodiscard]] CanMove plan_can_move(const ArmGeometry& arm, const JointLimits& limits, const JointState& start,
                                    const Eigen::Vector3d& base_target_m, const Eigen::Vector3d& approach) noexcept;

// The controller's step: re-plan from `state` to rest at `goal_rad` and
// advance `dt` along it. Re-planning every cycle follows the same path as
// one plan sampled (the profiles are time-optimal, so their tails are too);
// a new goal takes effect at once with no velocity jump. nullopt for a
// non-finite state or goal.
[[nodiscard]] std::optional<JointState> step(const JointLimits& limits, const JointState& state,
                                             const JointVector& goal_rad, std::chrono::duration<double> dt) noexcept;

}  // namespace leadtime::models
