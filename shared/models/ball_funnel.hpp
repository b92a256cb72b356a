#pragma once

// The projected trajectory of the ball with its uncertainty funnel (thesis
// §4.3; docs/catching.md): from an estimate, carried forward without
// measurements (predict_ball), one sample every dt_s — centre, direction of
// flight, and the ellipse of the position covariance projected on the plane
// square to that direction, scaled to `sigmas` standard deviations (2σ:
// where the ball will be with about 86 % probability, in that plane). The
// samples stop when the ball passes behind `stop_x_m` (the arm), reaches
// the floor, or after `horizon_s`. The console draws them (its
// state frame's catching.trajectory, docs/console-frames.md).

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <span>

#include "shared/models/ball_filter.hpp"

namespace leadtime::models {

struct FunnelParams {
  double dt_s = 0.02;
  double horizon_s = 3.0;
  double sigmas = 2.0;
  double stop_x_m = -0.5;  // behind the arm's base (the catching room's x = 0)
  double floor_z_m = 0.0;
};

struct FunnelSample {
  double t_s = 0.0;  // after the estimate's time
  Eigen::Vector3d centre_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction = Eigen::Vector3d::UnitX();  // unit
  std::array<double, 2> semi_axes_m{};                   // a ≥ b ≥ 0
  Eigen::Vector3d axis_a = Eigen::Vector3d::UnitY();     // unit, square to direction
  Eigen::Vector3d axis_b = Eigen::Vector3d::UnitZ();
};

// The σ-scaled ellipse of position covariance `p_m2` across `direction`.
void cross_section(const Eigen::Matrix3d& p_m2, const Eigen::Vector3d& direction, double sigmas,
                   FunnelSample& out) noexcept;

// Writes up to out.size() samples, the first at the estimate itself;
// returns how many. None for an invalid estimate or a ball at rest.
[[nodiscard]] std::size_t project_funnel(const BallFilterParams& filter, const FunnelParams& params,
                                         const BallEstimate& estimate, std::span<FunnelSample> out) noexcept;

}  // namespace leadtime::models
