#include "shared/models/arm_kinematics.hpp"

#include <gtest/gtest.h>

#include <numbers>

namespace leadtime::models {
namespace {

constexpr double deg = std::numbers::pi / 180.0;

const ArmGeometry& puma() {
  const ArmGeometry* arm = find_arm_model("puma-like");
  EXPECT_NE(arm, nullptr);
  return *arm;
}

Eigen::Vector3d tool_position(const JointVector& q) {
  return forward_kinematics(puma(), q)[arm_joints].translation();
}

TEST(ArmKinematics, OnlyKnownModelsAreFound) {
  EXPECT_EQ(find_arm_model("puma-like")->model, "puma-like");
  EXPECT_EQ(find_arm_model("puma"), nullptr);
  EXPECT_EQ(find_arm_model(""), nullptr);
  EXPECT_EQ(known_arm_models(), "puma-like");
}

// Home: upper arm straight up from the shoulder (0.30 m above the base),
// the shoulder offset 0.10 m to the right, forearm (0.33 m) and the wrist
// to the can (0.12 m) pointing forward, the can's axis along +x.
TEST(ArmKinematics, HomePoseByHand) {
  const ArmFrames f = forward_kinematics(puma(), puma().home_rad);
  EXPECT_LT((f[1].translation() - Eigen::Vector3d(0.0, 0.0, 0.30)).norm(), 1e-12);
  EXPECT_LT((f[2].translation() - Eigen::Vector3d(0.0, 0.0, 0.65)).norm(), 1e-12);  // elbow
  EXPECT_LT((f[4].translation() - Eigen::Vector3d(0.33, -0.10, 0.65)).norm(), 1e-12);  // wrist centre
  EXPECT_LT((f[6].translation() - Eigen::Vector3d(0.45, -0.10, 0.65)).norm(), 1e-12);
  EXPECT_LT((f[6].linear().col(2) - Eigen::Vector3d::UnitX()).norm(), 1e-12);
  EXPECT_LT((shoulder_in_base(puma()) - f[1].translation()).norm(), 1e-12);
}

// Joint 1 turns the whole arm about the vertical through the base.
TEST(ArmKinematics, WaistTurnsAboutVertical) {
  JointVector q = puma().home_rad;
  const Eigen::Vector3d p0 = tool_position(q);
  q[0] = 30 * deg;
  const Eigen::Vector3d p1 = tool_position(q);
  EXPECT_NEAR(p1.z(), p0.z(), 1e-12);
  EXPECT_NEAR(p1.head<2>().norm(), p0.head<2>().norm(), 1e-12);
  const Eigen::Vector3d expected = Eigen::AngleAxisd(30 * deg, Eigen::Vector3d::UnitZ()) * p0;
  EXPECT_LT((p1 - expected).norm(), 1e-12);
}

// A straight elbow (joint 3 at 270°) reaches 0.35 + 0.33 + 0.12 m from the
// shoulder, beside it by the 0.10 m offset; the wrist joints never move the
// wrist centre (a spherical wrist).
TEST(ArmKinematics, StretchedReachAndSphericalWrist) {
  JointVector q = puma().home_rad;
  q[2] = 270 * deg;
  const ArmFrames f = forward_kinematics(puma(), q);
  const Eigen::Vector3d from_shoulder = f[6].translation() - shoulder_in_base(puma());
  EXPECT_NEAR(from_shoulder.norm(), std::hypot(0.35 + 0.33 + 0.12, 0.10), 1e-12);
  JointVector turned = q;
  turned[3] = 40 * deg;
  turned[4] = -70 * deg;
  turned[5] = 100 * deg;
  const ArmFrames g = forward_kinematics(puma(), turned);
  EXPECT_LT((g[4].translation() - f[4].translation()).norm(), 1e-12);
  EXPECT_NEAR((g[6].translation() - g[4].translation()).norm(), 0.12, 1e-12);
}

TEST(ArmKinematics, FramesStayRigidAndHomeIsWithinLimits) {
  JointVector q;
  q << 0.3, 1.2, 3.5, -0.7, 0.9, 2.0;
  for (const auto& frame : forward_kinematics(puma(), q)) {
    EXPECT_LT((frame.linear() * frame.linear().transpose() - Eigen::Matrix3d::Identity()).norm(), 1e-12);
    EXPECT_NEAR(frame.linear().determinant(), 1.0, 1e-12);
  }
  for (std::size_t i = 0; i < arm_joints; ++i) {
    const DhLink& l = puma().links[i];
    EXPECT_LT(l.min_rad, l.max_rad);
    EXPECT_GE(puma().home_rad[static_cast<Eigen::Index>(i)], l.min_rad) << "joint " << i + 1;
    EXPECT_LE(puma().home_rad[static_cast<Eigen::Index>(i)], l.max_rad) << "joint " << i + 1;
  }
}

}  // namespace
}  // namespace leadtime::models
