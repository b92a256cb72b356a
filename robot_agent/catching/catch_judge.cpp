#include "robot_agent/catching/catch_judge.hpp"

#include <algorithm>
#include <cmath>

namespace leadtime::agent {

CatchJudge::CatchJudge(double can_radius_m, double ball_radius_m) noexcept
    : clearance_m_(std::max(0.0, can_radius_m - ball_radius_m)) {}

void CatchJudge::start() noexcept {
  outcome_ = ThrowOutcome::in_flight;
  closest_m_ = std::numeric_limits<double>::infinity();
}

ThrowOutcome CatchJudge::observe(const Eigen::Vector3d& from, const Eigen::Vector3d& to, const CanPose& can) noexcept {
  if (outcome_ != ThrowOutcome::in_flight) return outcome_;
  if (!from.allFinite() || !to.allFinite() || !can.rim_centre_m.allFinite() || !can.axis.allFinite()) return outcome_;
  // Closest approach of the segment to the opening's centre.
  const Eigen::Vector3d d = to - from;
  const double len2 = d.squaredNorm();
  const double u = len2 > 0.0 ? std::clamp((can.rim_centre_m - from).dot(d) / len2, 0.0, 1.0) : 0.0;
  closest_m_ = std::min(closest_m_, (from + u * d - can.rim_centre_m).norm());
  // Through the rim's plane, inwards (from outside the can to inside).
  const double before = (from - can.rim_centre_m).dot(can.axis);
  const double after = (to - can.rim_centre_m).dot(can.axis);
  if (before > 0.0 && after <= 0.0) {
    const Eigen::Vector3d crossing = from + (before / (before - after)) * d;
    const Eigen::Vector3d off_axis = (crossing - can.rim_centre_m) - (crossing - can.rim_centre_m).dot(can.axis) * can.axis;
    if (off_axis.norm() <= clearance_m_) outcome_ = ThrowOutcome::caught;
  }
  return outcome_;
}

void CatchJudge::end_missed() noexcept {
  if (outcome_ == ThrowOutcome::in_flight) outcome_ = ThrowOutcome::missed;
}

}  // namespace leadtime::agent
