#include "shared/models/arm_kinematics.hpp"

#include <numbers>

namespace leadtime::models {

namespace {

constexpr double pi = std::numbers::pi;
constexpr double deg = pi / 180.0;

// A Puma-560-like arm sized for a 60×60 cm catching window in front of it:
// 0.35 m upper arm, 0.33 m forearm, a 0.10 m shoulder offset (the Puma's
// d3), and 0.12 m from the wrist centre to the base of a can 9 cm across
// (inner radius 4.5 cm) and 12 cm deep. In this table's convention joint 2
// at 90° points the upper arm straight up, joint 3 at 270° stretches the
// elbow and at 180° holds the forearm square to the upper arm; the limits
// keep the upper arm above the table (joint 2 in −10°…190°) and the forearm
// off the upper arm (joint 3 in 100°…270°). Home: upper arm up, forearm
// and can pointing forward (x).
ArmGeometry make_puma_like() {
  ArmGeometry arm;
  arm.model = "puma-like";
  arm.links = {{
      {0.00, pi / 2, 0.30, 0.0, -160 * deg, 160 * deg},
      {0.35, 0.0, 0.00, 0.0, -10 * deg, 190 * deg},
      {0.00, -pi / 2, 0.10, 0.0, 100 * deg, 270 * deg},
      {0.00, pi / 2, 0.33, 0.0, -170 * deg, 170 * deg},
      {0.00, -pi / 2, 0.00, 0.0, -120 * deg, 120 * deg},
      {0.00, 0.0, 0.12, 0.0, -266 * deg, 266 * deg},
  }};
  arm.can_radius_m = 0.045;
  arm.can_depth_m = 0.12;
  arm.home_rad << 0.0, 90 * deg, 180 * deg, 0.0, 0.0, 0.0;
  return arm;
}

const ArmGeometry puma_like = make_puma_like();

Eigen::Isometry3d link_transform(const DhLink& link, double q_rad) noexcept {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.rotate(Eigen::AngleAxisd(q_rad + link.theta_offset_rad, Eigen::Vector3d::UnitZ()));
  t.translate(Eigen::Vector3d(link.a_m, 0.0, link.d_m));  // Tz(d) then Tx(a): they commute
  t.rotate(Eigen::AngleAxisd(link.alpha_rad, Eigen::Vector3d::UnitX()));
  return t;
}

}  // namespace

const ArmGeometry* find_arm_model(std::string_view model) noexcept {
  return model == puma_like.model ? &puma_like : nullptr;
}

std::string_view known_arm_models() noexcept {
  return "puma-like";
}

ArmFrames forward_kinematics(const ArmGeometry& arm, const JointVector& q_rad) noexcept {
  ArmFrames frames;
  frames[0] = Eigen::Isometry3d::Identity();
  for (std::size_t i = 0; i < arm_joints; ++i) {
    frames[i + 1] = frames[i] * link_transform(arm.links[i], q_rad[static_cast<Eigen::Index>(i)]);
  }
  return frames;
}

Eigen::Vector3d shoulder_in_base(const ArmGeometry& arm) noexcept {
  return {0.0, 0.0, arm.links[0].d_m};
}

}  // namespace leadtime::models
