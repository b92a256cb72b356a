#include "shared/models/ball_funnel.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>

namespace leadtime::models {

namespace {

constexpr double min_speed_mps = 0.05;  // slower than this, a ball has no direction of flight

}  // namespace

void cross_section(const Eigen::Matrix3d& p_m2, const Eigen::Vector3d& direction, double sigmas,
                   FunnelSample& out) noexcept {
  const Eigen::Vector3d d = direction.normalized();
  // A horizontal first axis where the flight is not vertical; the second completes the frame.
  Eigen::Vector3d e1 = Eigen::Vector3d::UnitZ().cross(d);
  if (e1.norm() < 1e-6) e1 = Eigen::Vector3d::UnitX().cross(d);
  e1.normalize();
  const Eigen::Vector3d e2 = d.cross(e1);
  Eigen::Matrix<double, 3, 2> e;
  e << e1, e2;
  const Eigen::Matrix2d c = e.transpose() * p_m2 * e;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(c);
  const Eigen::Vector2d lambda = eig.eigenvalues();  // ascending
  const Eigen::Matrix2d u = eig.eigenvectors();
  out.direction = d;
  out.semi_axes_m = {sigmas * std::sqrt(std::max(0.0, lambda(1))), sigmas * std::sqrt(std::max(0.0, lambda(0)))};
  out.axis_a = (e * u.col(1)).normalized();
  out.axis_b = d.cross(out.axis_a);
}

std::size_t project_funnel(const BallFilterParams& filter, const FunnelParams& params, const BallEstimate& estimate,
                           std::span<FunnelSample> out) noexcept {
  if (!estimate.valid || out.empty() || !(params.dt_s > 0.0)) return 0;
  BallEstimate e = estimate;
  const auto dt = std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(params.dt_s));
  std::size_t n = 0;
  for (double t = 0.0; n < out.size() && t <= params.horizon_s + 1e-9; t += params.dt_s) {
    const BallState& s = e.state;
    if (!s.position_m.allFinite() || !e.covariance.allFinite()) break;
    if (s.velocity_mps.norm() < min_speed_mps) break;
    if (n > 0 && (s.position_m.x() < params.stop_x_m || s.position_m.z() < params.floor_z_m)) break;
    FunnelSample& sample = out[n++];
    sample.t_s = t;
    sample.centre_m = s.position_m;
    cross_section(e.covariance.block<3, 3>(0, 0), s.velocity_mps, params.sigmas, sample);
    e = predict_ball(filter, e, e.time + dt);
  }
  return n;
}

}  // namespace leadtime::models
