#include "shared/models/arm_ik.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "shared/core/error.hpp"

namespace leadtime::models {

namespace {

constexpr double pi = std::numbers::pi;
constexpr double two_pi = 2.0 * pi;

// A solution may sit this far beyond a limit (rounding at a limit, e.g. the
// stretched elbow); it is then clamped onto it. 1e-10 rad moves the can
// < 1e-10 m at the arm's 0.8 m reach.
constexpr double limit_tolerance_rad = 1e-10;
// Below this |sin θ5| the wrist is singular (joints 4 and 6 share an axis):
// joint 4 stays where it is and the flipped wrist adds nothing.
constexpr double wrist_singular_sin = 1e-10;
// Rounding room on the reach tests, in the squared-length and cosine units.
constexpr double reach_tolerance = 1e-12;

double offset(const ArmGeometry& arm, int joint) noexcept {
  return arm.links[static_cast<std::size_t>(joint)].theta_offset_rad;
}

// The 2π equivalent of `angle_rad` within the joint's limits nearest
// `near_rad`; false when none is.
bool fit_into_limits(const DhLink& link, double angle_rad, double near_rad, double& out_rad) noexcept {
  bool found = false;
  double best_gap = 0.0;
  for (int k = -2; k <= 2; ++k) {
    const double candidate = angle_rad + k * two_pi;
    if (candidate < link.min_rad - limit_tolerance_rad || candidate > link.max_rad + limit_tolerance_rad) continue;
    const double gap = std::abs(candidate - near_rad);
    if (!found || gap < best_gap) {
      found = true;
      best_gap = gap;
      out_rad = std::clamp(candidate, link.min_rad, link.max_rad);
    }
  }
  return found;
}

// base_R_link3 from the first three joint angles (θ, offsets included).
Eigen::Matrix3d base_R_link3(const ArmGeometry& arm, double theta1, double theta2, double theta3) noexcept {
  const auto z = Eigen::Vector3d::UnitZ();
  const auto x = Eigen::Vector3d::UnitX();
  return (Eigen::AngleAxisd(theta1, z) * Eigen::AngleAxisd(arm.links[0].alpha_rad, x) * Eigen::AngleAxisd(theta2, z) *
          Eigen::AngleAxisd(arm.links[1].alpha_rad, x) * Eigen::AngleAxisd(theta3, z) *
          Eigen::AngleAxisd(arm.links[2].alpha_rad, x))
      .toRotationMatrix();
}

void check_value(const ArmGeometry& arm, std::size_t link, std::string_view field, double value, double wanted) {
  if (std::abs(value - wanted) <= 1e-9) return;
  throw Error("arm model '" + std::string(arm.model) + "': link " + std::to_string(link + 1) + " " +
              std::string(field) + " is " + std::to_string(value) + ", the closed-form inverse kinematics needs " +
              std::to_string(wanted));
}

}  // namespace

Eigen::Vector3d approach_facing(const Eigen::Vector3d& ball_velocity_mps) noexcept {
  const double speed = ball_velocity_mps.norm();
  if (!std::isfinite(speed) || speed < 1e-6) return default_approach();
  return -ball_velocity_mps / speed;
}

std::string_view to_string(IkStatus status) noexcept {
  switch (status) {
    case IkStatus::ok:
      return "ok";
    case IkStatus::invalid_input:
      return "invalid input";
    case IkStatus::unreachable:
      return "unreachable";
    case IkStatus::outside_limits:
      return "outside joint limits";
  }
  return "unknown";
}

JointVector ik_default_weights() noexcept {
  JointVector w;
  w << 1.0, 1.0, 1.0, 0.5, 0.5, 0.5;
  return w;
}

void require_ik_structure(const ArmGeometry& arm) {
  constexpr double half_pi = pi / 2;
  const std::array<double, arm_joints> alpha = {half_pi, 0.0, -half_pi, half_pi, -half_pi, 0.0};
  for (std::size_t i = 0; i < arm_joints; ++i) {
    const DhLink& l = arm.links[i];
    check_value(arm, i, "alpha_rad", l.alpha_rad, alpha[i]);
    if (i != 1) check_value(arm, i, "a_m", l.a_m, 0.0);
    if (i == 1 || i == 4) check_value(arm, i, "d_m", l.d_m, 0.0);
    if (!(l.min_rad < l.max_rad)) {
      throw Error("arm model '" + std::string(arm.model) + "': link " + std::to_string(i + 1) +
                  " min_rad must be below max_rad");
    }
  }
  if (!(arm.links[1].a_m > 0.0) || !(arm.links[3].d_m > 0.0)) {
    throw Error("arm model '" + std::string(arm.model) +
                "': the upper arm (link 2 a_m) and forearm (link 4 d_m) must be longer than zero");
  }
}

IkSolutions solve_ik_all(const ArmGeometry& arm, const Eigen::Vector3d& base_target_m, const Eigen::Vector3d& approach,
                         const JointVector& q_current_rad) noexcept {
  IkSolutions out;
  const double approach_norm = approach.norm();
  if (!base_target_m.allFinite() || !q_current_rad.allFinite() || !std::isfinite(approach_norm) ||
      approach_norm < 1e-9) {
    return out;  // invalid_input
  }
  const Eigen::Vector3d unit_approach = approach / approach_norm;

  const double d1 = arm.links[0].d_m;
  const double a2 = arm.links[1].a_m;
  const double d3 = arm.links[2].d_m;
  const double d4 = arm.links[3].d_m;

  // The wrist centre relative to the shoulder's height on the base axis:
  //   wrist = Rz(θ1)·(r, −d3, h),  r = a2·c2 − d4·s23,  h = a2·s2 + d4·c23.
  const Eigen::Vector3d wrist = wrist_centre_for(arm, base_target_m, unit_approach) - Eigen::Vector3d(0, 0, d1);
  const double r_squared = wrist.x() * wrist.x() + wrist.y() * wrist.y() - d3 * d3;
  out.status = IkStatus::unreachable;
  if (r_squared < -reach_tolerance) return out;  // the wrist centre lies inside the shoulder offset's cylinder
  const double r_abs = std::sqrt(std::max(r_squared, 0.0));
  const double h = wrist.z();
  // Law of cosines on upper arm and forearm: |(r, h)|² = a2² + d4² − 2·a2·d4·s3.
  const double sin3 = -(r_squared + h * h - a2 * a2 - d4 * d4) / (2.0 * a2 * d4);
  if (std::abs(sin3) > 1.0 + reach_tolerance) return out;  // beyond the stretched or folded elbow
  const double s3 = std::clamp(sin3, -1.0, 1.0);
  const double c3_abs = std::sqrt(std::max(0.0, 1.0 - s3 * s3));
  const double wrist_azimuth = std::atan2(wrist.y(), wrist.x());

  out.status = IkStatus::outside_limits;
  JointVector q;
  for (const bool lefty : {false, true}) {
    if (lefty && r_abs == 0.0) continue;  // the two shoulders coincide
    const double r = lefty ? -r_abs : r_abs;
    const double theta1 = wrist_azimuth + std::atan2(d3, r);
    if (!fit_into_limits(arm.links[0], theta1 - offset(arm, 0), q_current_rad[0], q[0])) continue;
    for (const bool elbow_flipped : {false, true}) {
      if (elbow_flipped && c3_abs == 0.0) continue;        // stretched: one elbow
      const double c3 = elbow_flipped ? c3_abs : -c3_abs;  // home holds the forearm square, c3 = −1
      const double theta3 = std::atan2(s3, c3);
      const double theta2 = std::atan2(h, r) - std::atan2(d4 * c3, a2 - d4 * s3);
      if (!fit_into_limits(arm.links[1], theta2 - offset(arm, 1), q_current_rad[1], q[1]) ||
          !fit_into_limits(arm.links[2], theta3 - offset(arm, 2), q_current_rad[2], q[2])) {
        continue;
      }
      // The can's axis in link 3's frame: (−c4·s5, −s4·s5, c5).
      const Eigen::Vector3d axis = base_R_link3(arm, theta1, theta2, theta3).transpose() * unit_approach;
      const double s5_abs = std::hypot(axis.x(), axis.y());
      const bool singular = s5_abs < wrist_singular_sin;
      for (const bool wrist_flipped : {false, true}) {
        if (wrist_flipped && singular) continue;
        const double s5 = wrist_flipped ? -s5_abs : s5_abs;
        const double theta5 = std::atan2(s5, axis.z());
        const double theta4 =
            singular ? std::clamp(q_current_rad[3], arm.links[3].min_rad, arm.links[3].max_rad) + offset(arm, 3)
                     : std::atan2(-axis.y() / s5, -axis.x() / s5);
        if (!fit_into_limits(arm.links[3], theta4 - offset(arm, 3), q_current_rad[3], q[3]) ||
            !fit_into_limits(arm.links[4], theta5 - offset(arm, 4), q_current_rad[4], q[4])) {
          continue;
        }
        // The can is round: its roll stays.
        q[5] = std::clamp(q_current_rad[5], arm.links[5].min_rad, arm.links[5].max_rad);
        out.q_rad[out.count] = q;
        out.branch[out.count] = {lefty, elbow_flipped, wrist_flipped};
        ++out.count;
      }
    }
  }
  if (out.count > 0) out.status = IkStatus::ok;
  return out;
}

IkResult solve_ik(const ArmGeometry& arm, const Eigen::Vector3d& base_target_m, const Eigen::Vector3d& approach,
                  const JointVector& q_current_rad, const JointVector& weights) noexcept {
  const IkSolutions all = solve_ik_all(arm, base_target_m, approach, q_current_rad);
  IkResult result;
  result.status = all.status;
  result.q_rad = q_current_rad;
  double best = 0.0;
  for (std::size_t i = 0; i < all.count; ++i) {
    const double distance = (weights.array() * (all.q_rad[i] - q_current_rad).array().square()).sum();
    if (i == 0 || distance < best) {
      best = distance;
      result.q_rad = all.q_rad[i];
      result.branch = all.branch[i];
    }
  }
  return result;
}

}  // namespace leadtime::models
