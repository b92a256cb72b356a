#pragma once

// The catching arm (docs/catching.md, thesis §4.0.1): a six-joint arm in the
// Puma 560 configuration — a vertical waist joint, shoulder and elbow joints
// about horizontal axes, and a spherical wrist — carrying a catching can.
// The links are given by standard Denavit–Hartenberg parameters,
//   base_T_link(i) = base_T_link(i-1) · Rz(θi + offset_i) · Tz(d_i) · Tx(a_i) · Rx(α_i),
// so the same table drives the agent's controller, the server's predictor and
// the console's drawing (the scene frame carries it).
//
// Frames: the arm's base frame has z up and x pointing where the arm faces at
// joint 1 = 0 (towards the launcher in the shipped catching room). Joint 2
// (the shoulder) sits `links[0].d_m` above the base; the virtual walls of
// Fig. 4.9 are centred on it.

#include <Eigen/Geometry>
#include <array>
#include <cstddef>
#include <string_view>

namespace leadtime::models {

inline constexpr std::size_t arm_joints = 6;

struct DhLink {
  double a_m = 0.0;               // along the new x
  double alpha_rad = 0.0;         // about the new x
  double d_m = 0.0;               // along the previous z
  double theta_offset_rad = 0.0;  // added to the joint angle
  double min_rad = 0.0;           // joint limits
  double max_rad = 0.0;
};

using JointVector = Eigen::Matrix<double, arm_joints, 1>;

struct ArmGeometry {
  std::string_view model;  // the name a map's `arm` line uses
  std::array<DhLink, arm_joints> links;
  double can_radius_m = 0.0;  // the catching can's inner radius
  double can_depth_m = 0.0;   // from its base (the tool frame's origin) to its rim, along the tool z
  JointVector home_rad = JointVector::Zero();
};

// The arms this build knows, by the name a map gives; nullptr for another.
[[nodiscard]] const ArmGeometry* find_arm_model(std::string_view model) noexcept;
// "puma-like" (the list a refusal names).
[[nodiscard]] std::string_view known_arm_models() noexcept;

// base_T_link for links 0 (the base itself) to 6 (the tool: the can's base,
// its z axis the can's axis, pointing out of the opening).
using ArmFrames = std::array<Eigen::Isometry3d, arm_joints + 1>;

[[nodiscard]] ArmFrames forward_kinematics(const ArmGeometry& arm, const JointVector& q_rad) noexcept;

// Where joint 2 (the shoulder) is in the base frame.
[[nodiscard]] Eigen::Vector3d shoulder_in_base(const ArmGeometry& arm) noexcept;

}  // namespace leadtime::models
