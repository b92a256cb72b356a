#include "shared/models/ballistics.hpp"

#include <algorithm>
#include <cmath>

namespace leadtime::models {

Eigen::Vector3d ball_acceleration(const BallisticsParams& params, const Eigen::Vector3d& velocity_mps) noexcept {
  return -params.drag_per_m * velocity_mps.norm() * velocity_mps + params.gravity_mps2;
}

BallState ballistic_step(const BallisticsParams& params, const BallState& s, double dt_s) noexcept {
  const Eigen::Vector3d& v1 = s.velocity_mps;
  const Eigen::Vector3d a1 = ball_acceleration(params, v1);
  const Eigen::Vector3d v2 = v1 + 0.5 * dt_s * a1;
  const Eigen::Vector3d a2 = ball_acceleration(params, v2);
  const Eigen::Vector3d v3 = v1 + 0.5 * dt_s * a2;
  const Eigen::Vector3d a3 = ball_acceleration(params, v3);
  const Eigen::Vector3d v4 = v1 + dt_s * a3;
  const Eigen::Vector3d a4 = ball_acceleration(params, v4);
  BallState next;
  next.position_m = s.position_m + (dt_s / 6.0) * (v1 + 2.0 * v2 + 2.0 * v3 + v4);
  next.velocity_mps = v1 + (dt_s / 6.0) * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
  return next;
}

BallState propagate(const BallisticsParams& params, const BallState& state, double duration_s,
                    double max_step_s) noexcept {
  if (!(std::isfinite(duration_s) && max_step_s > 0.0) || duration_s == 0.0) return state;
  const double steps = std::max(1.0, std::ceil(std::abs(duration_s) / max_step_s));
  const double dt = duration_s / steps;
  BallState s = state;
  for (long i = 0; i < static_cast<long>(steps); ++i) s = ballistic_step(params, s, dt);
  return s;
}

Eigen::Matrix3d drag_jacobian(const BallisticsParams& params, const Eigen::Vector3d& velocity_mps) noexcept {
  const double speed = velocity_mps.norm();
  if (speed < 1e-9) return Eigen::Matrix3d::Zero();
  return -params.drag_per_m * (speed * Eigen::Matrix3d::Identity() + velocity_mps * velocity_mps.transpose() / speed);
}

}  // namespace leadtime::models
