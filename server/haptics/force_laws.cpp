#include "server/haptics/force_laws.hpp"

#include <algorithm>
#include <cmath>

namespace leadtime::haptics {

Eigen::Vector2d rest_point(const DrivingForceParams& p, const HandleMapping& m, const FeltState& felt,
                           bool rotate_mode) noexcept {
  if (rotate_mode) return {-p.turn_rate_scale_m_per_radps * felt.turn_rate_radps, 0.0};
  const HandlePoint h = m.to_handle(felt.speed_mps, felt.curvature_per_m);
  return {h.x_m, h.y_m};
}

DrivingForces driving_forces(const DrivingForceParams& p, const HandleMapping& m, const Eigen::Vector2d& handle_m,
                             const Eigen::Vector2d& handle_velocity_mps, const FeltState& felt,
                             bool rotate_mode) noexcept {
  DrivingForces f;
  const Eigen::Vector2d rest = rest_point(p, m, felt, rotate_mode);
  f.spring = {-p.spring_x_n_per_m * (handle_m.x() - rest.x()), -p.spring_y_n_per_m * (handle_m.y() - rest.y())};
  f.damping = -p.damping_n_s_per_m * handle_velocity_mps;
  f.zero_pull = -p.zero_pull_n_per_m * handle_m;
  return f;
}

drive::Command handle_command(const DrivingForceParams& p, const HandleMapping& m, const drive::Params& limits,
                              const Eigen::Vector2d& handle_m, bool rotate_mode) noexcept {
  if (rotate_mode) {
    drive::Command c;
    c.mode = drive::Command::Mode::spin;
    c.turn_rate_radps = std::clamp(-handle_m.x() / p.turn_rate_scale_m_per_radps, -limits.max_turn_rate_radps,
                                   limits.max_turn_rate_radps);
    return c;
  }
  return m.to_command({handle_m.x(), handle_m.y()}, limits);
}

double CurvatureFilter::update(double speed_mps, double turn_rate_radps, double commanded_curvature_per_m,
                               double dt_s) noexcept {
  const double speed = std::abs(speed_mps);
  if (speed > p_.min_speed_mps) {
    // Weighted by distance: at speed the newest arc dominates, crawling it barely moves.
    const double w = 1.0 - std::exp(-speed * dt_s / p_.distance_constant_m);
    curvature_ += w * (turn_rate_radps / speed_mps - curvature_);
  }
  const double pull = 1.0 - std::exp(-p_.command_pull_per_s * dt_s);
  curvature_ += pull * (commanded_curvature_per_m - curvature_);
  return curvature_;
}

}  // namespace leadtime::haptics
