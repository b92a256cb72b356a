#include "server/intent/hand_filter.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace leadtime::intent {

void HandFilter::reset(const Eigen::Vector3d& position_m) noexcept {
  state_.rows.setZero();
  state_.rows.row(0) = position_m.transpose();
  covariance_.setZero();
  const double p = params_.position_noise_m;
  covariance_(0, 0) = p * p;
  covariance_(1, 1) = params_.initial_velocity_sigma_mps * params_.initial_velocity_sigma_mps;
  covariance_(2, 2) = params_.initial_acceleration_sigma_mps2 * params_.initial_acceleration_sigma_mps2;
  covariance_(3, 3) = params_.initial_jerk_sigma_mps3 * params_.initial_jerk_sigma_mps3;
}

void HandFilter::update(double dt_s, const Eigen::Vector3d& position_m) noexcept {
  const double t = dt_s, t2 = t * t, t3 = t2 * t;
  Eigen::Matrix4d f;
  f << 1.0, t, t2 / 2.0, t3 / 6.0,  //
      0.0, 1.0, t, t2 / 2.0,        //
      0.0, 0.0, 1.0, t,             //
      0.0, 0.0, 0.0, 1.0;
  // Q = q ∫₀ᵗ φ(s)φ(s)ᵀ ds with φ(s) = (s³/6, s²/2, s, 1): white snap.
  const double q = params_.snap_psd, t4 = t3 * t, t5 = t4 * t, t6 = t5 * t, t7 = t6 * t;
  Eigen::Matrix4d noise;
  noise << t7 / 252.0, t6 / 72.0, t5 / 30.0, t4 / 24.0,  //
      t6 / 72.0, t5 / 20.0, t4 / 8.0, t3 / 6.0,          //
      t5 / 30.0, t4 / 8.0, t3 / 3.0, t2 / 2.0,           //
      t4 / 24.0, t3 / 6.0, t2 / 2.0, t;
  state_.rows = f * state_.rows;
  covariance_ = f * covariance_ * f.transpose() + q * noise;

  // Position measured on every axis with the same σ: one gain for all three.
  const double r = params_.position_noise_m * params_.position_noise_m;
  const Eigen::Vector4d gain = covariance_.col(0) / (covariance_(0, 0) + r);
  const Eigen::RowVector3d innovation = position_m.transpose() - state_.rows.row(0);
  state_.rows += gain * innovation;
  covariance_ -= gain * covariance_.row(0);
  covariance_ = 0.5 * (covariance_ + covariance_.transpose());  // stays symmetric over millions of steps
}

double HandFilter::velocity_sigma_mps() const noexcept {
  return std::sqrt(std::max(covariance_(1, 1), 0.0));
}

double time_to_speed_peak_s(const Eigen::Vector3d& v, const Eigen::Vector3d& a, const Eigen::Vector3d& j,
                            double horizon_s) noexcept {
  // d|v|²/dh = 2·v(h)·a(h); scanned in 2 ms steps, the zero interpolated.
  constexpr double step_s = 0.002;
  double previous = v.dot(a);
  if (!(previous > 0.0)) return -1.0;
  for (double h = step_s; h <= horizon_s + 1e-12; h += step_s) {
    const Eigen::Vector3d vh = v + a * h + j * (0.5 * h * h);
    const Eigen::Vector3d ah = a + j * h;
    const double now = vh.dot(ah);
    if (now <= 0.0) return h - step_s * now / (now - previous);
    previous = now;
  }
  return horizon_s + 1.0;  // not within the horizon
}

}  // namespace leadtime::intent
