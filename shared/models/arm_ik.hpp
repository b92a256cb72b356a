#pragma once

// Closed-form inverse kinematics of the catching arm (shared/models/
// arm_kinematics.hpp): where the joints must be for the catching can's base
// to sit at a commanded point with the can's axis along a chosen direction.
//
// The can is round, so a command fixes five of the six degrees of freedom:
// its base position (3) and its axis, the tool z (2). The roll about that
// axis is left where joint 6 already is. The solution is the classic Puma
// 560 closed form for a spherical wrist: the wrist centre is the can's base
// less d6 along the axis; joints 1–3 put the wrist centre there, the
// shoulder offset d3 exactly (two shoulder and two elbow branches); joints
// 4–5 then point the can (two wrist branches). Up to eight solutions; the
// joint limits keep some of them.
//
// Hot-path functions are noexcept, allocation-free and never throw; a
// target the arm cannot take is an IkStatus.

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "shared/models/arm_kinematics.hpp"

namespace leadtime::models {

// The default can axis in the base frame: +x, towards the launcher, so the
// opening faces the incoming ball (the home pose's axis).
[[nodiscard]] inline Eigen::Vector3d default_approach() noexcept {
  return Eigen::Vector3d::UnitX();
}

// The axis that faces a ball arriving with `ball_velocity_mps` (against its
// motion); the default approach for a ball barely moving or a non-finite one.
[[nodiscard]] Eigen::Vector3d approach_facing(const Eigen::Vector3d& ball_velocity_mps) noexcept;

enum class IkStatus : std::uint8_t {
  ok = 0,
  invalid_input,   // a non-finite target, approach or current pose, or a zero approach
  unreachable,     // no joint angles at all put the can there with that axis
  outside_limits,  // only solutions beyond a joint limit
};
[[nodiscard]] std::string_view to_string(IkStatus status) noexcept;

// Which of the eight solutions. At the home pose all three are false.
struct IkBranch {
  bool lefty = false;          // joint 1 turned ~180° from the wrist centre, the upper arm reaching back over the top
  bool elbow_flipped = false;  // the other elbow (joint 3 beyond 270°: outside this arm's limits)
  bool wrist_flipped = false;  // joint 4 turned by π and joint 5 negated
  friend bool operator==(const IkBranch&, const IkBranch&) = default;
};

inline constexpr std::size_t ik_max_solutions = 8;

// Every solution within the joint limits. Each joint angle is the 2π
// equivalent within its limits nearest the current pose's.
struct IkSolutions {
  IkStatus status = IkStatus::invalid_input;
  std::size_t count = 0;  // valid entries of q_rad and branch
  std::array<JointVector, ik_max_solutions> q_rad{};
  std::array<IkBranch, ik_max_solutions> branch{};
};

struct IkResult {
  IkStatus status = IkStatus::invalid_input;
  JointVector q_rad = JointVector::Zero();  // the current pose unless ok
  IkBranch branch;
};

// Weights of the joint distance that picks a solution: the heavier the
// joint's moving mass, the more its motion counts (the waist and shoulder
// swing the whole arm, the wrist only the can).
[[nodiscard]] JointVector ik_default_weights() noexcept;

// The solver assumes this arm's structure (a Puma: α = 90°, 0, −90°, 90°,
// −90°, 0; a1 = a3..a6 = 0; d2 = d5 = 0; a2, d4 non-zero). Throws
// leadtime::Error naming the model, link and field that differ, at set-up.
void require_ik_structure(const ArmGeometry& arm);

// All solutions within limits placing the can's base at `base_target_m`
// (base frame) with its axis along `approach` (normalised here); joint 6 keeps
// `q_current_rad`'s angle (clamped into its limits).
[[nodiscard]] IkSolutions solve_ik_all(const ArmGeometry& arm, const Eigen::Vector3d& base_target_m,
                                       const Eigen::Vector3d& approach, const JointVector& q_current_rad) noexcept;

// The solution within limits nearest `q_current_rad` by Σ wᵢ(Δqᵢ)², so a
// path of nearby targets keeps one branch and moves the joints little.
[[nodiscard]] IkResult solve_ik(const ArmGeometry& arm, const Eigen::Vector3d& base_target_m,
                                const Eigen::Vector3d& approach, const JointVector& q_current_rad,
                                const JointVector& weights = ik_default_weights()) noexcept;

// The wrist centre (joints 4–6 meet there) for the can's base at
// `base_target_m` with its axis along `unit_approach`.
[[nodiscard]] inline Eigen::Vector3d wrist_centre_for(const ArmGeometry& arm, const Eigen::Vector3d& base_target_m,
                                                      const Eigen::Vector3d& unit_approach) noexcept {
  return base_target_m - arm.links[5].d_m * unit_approach;
}

}  // namespace leadtime::models
