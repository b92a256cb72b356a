#include "shared/models/ball_filter.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <string>

#include "shared/core/error.hpp"

namespace leadtime::models {

namespace {

using Matrix36 = Eigen::Matrix<double, 3, 6>;
using Matrix63 = Eigen::Matrix<double, 6, 3>;

bool finite(const BallEstimate& e) noexcept {
  return e.state.position_m.allFinite() && e.state.velocity_mps.allFinite() && e.covariance.allFinite();
}

// One step of dt (may be negative) of state and covariance.
void step(const BallFilterParams& params, BallEstimate& e, double dt) noexcept {
  BallCovariance a = BallCovariance::Zero();
  a.block<3, 3>(0, 3).setIdentity();
  a.block<3, 3>(3, 3) = drag_jacobian(params.ballistics, e.state.velocity_mps);
  const BallCovariance f = BallCovariance::Identity() + a * dt + 0.5 * dt * dt * a * a;
  const double q = params.acceleration_noise_m2ps3;
  const double h = std::abs(dt);
  BallCovariance noise = BallCovariance::Zero();
  noise.block<3, 3>(0, 0).diagonal().setConstant(q * h * h * h / 3.0);
  noise.block<3, 3>(0, 3).diagonal().setConstant(q * h * h / 2.0);
  noise.block<3, 3>(3, 0).diagonal().setConstant(q * h * h / 2.0);
  noise.block<3, 3>(3, 3).diagonal().setConstant(q * h);
  e.covariance = f * e.covariance * f.transpose() + noise;
  e.state = ballistic_step(params.ballistics, e.state, dt);
}

}  // namespace

void validate(const BallFilterParams& p) {
  const auto positive = [](double v, const char* field) {
    if (!(std::isfinite(v) && v > 0.0)) throw Error(std::string("ball filter: ") + field + " must be a positive number");
  };
  if (!(std::isfinite(p.ballistics.drag_per_m) && p.ballistics.drag_per_m >= 0.0)) {
    throw Error("ball filter: drag_per_m must be a finite number ≥ 0");
  }
  if (!p.ballistics.gravity_mps2.allFinite()) throw Error("ball filter: gravity_mps2 must be finite");
  positive(p.acceleration_noise_m2ps3, "acceleration_noise_m2ps3");
  positive(p.initial_velocity_sigma_mps, "initial_velocity_sigma_mps");
  positive(p.gate_sigma, "gate_sigma");
  if (p.outliers_before_restart < 1) throw Error("ball filter: outliers_before_restart must be at least 1");
}

BallEstimate predict_ball(const BallFilterParams& params, const BallEstimate& estimate,
                          std::chrono::nanoseconds to) noexcept {
  if (!estimate.valid) return estimate;
  const double duration = std::chrono::duration<double>(to - estimate.time).count();
  BallEstimate e = estimate;
  e.time = to;
  if (duration == 0.0) return e;
  const double steps = std::max(1.0, std::ceil(std::abs(duration) / max_ballistic_step_s));
  const double dt = duration / steps;
  for (long i = 0; i < static_cast<long>(steps); ++i) step(params, e, dt);
  return e;
}

BallFilter::BallFilter(BallFilterParams params) : params_(params) {
  validate(params_);
}

void BallFilter::reset() noexcept {
  estimate_ = BallEstimate{};
  outliers_in_a_row_ = 0;
}

void BallFilter::start(std::chrono::nanoseconds t, const Eigen::Vector3d& point_m, const Eigen::Matrix3d& r) noexcept {
  estimate_.state.position_m = point_m;
  estimate_.state.velocity_mps.setZero();
  estimate_.covariance.setZero();
  estimate_.covariance.block<3, 3>(0, 0) = r;
  const double sv = params_.initial_velocity_sigma_mps;
  estimate_.covariance.block<3, 3>(3, 3).diagonal().setConstant(sv * sv);
  estimate_.time = t;
  estimate_.valid = true;
  outliers_in_a_row_ = 0;
}

BallUpdate BallFilter::update(std::chrono::nanoseconds t, const Eigen::Vector3d& point_m,
                              const Eigen::Matrix3d& r) noexcept {
  if (!point_m.allFinite() || !r.allFinite()) return BallUpdate::rejected_invalid;
  const Eigen::LLT<Eigen::Matrix3d> r_check(r);
  if (r_check.info() != Eigen::Success) return BallUpdate::rejected_invalid;
  if (!estimate_.valid) {
    start(t, point_m, r);
    return BallUpdate::started;
  }
  if (t < estimate_.time) return BallUpdate::rejected_old;

  BallEstimate predicted = predict_ball(params_, estimate_, t);
  const Eigen::Vector3d innovation = point_m - predicted.state.position_m;
  const Eigen::Matrix3d s = predicted.covariance.block<3, 3>(0, 0) + r;
  const Eigen::LLT<Eigen::Matrix3d> s_llt(s);
  const bool usable = finite(predicted) && s_llt.info() == Eigen::Success;
  const double distance2 = usable ? innovation.dot(s_llt.solve(innovation)) : 0.0;
  if (!usable || distance2 > params_.gate_sigma * params_.gate_sigma) {
    if (usable && ++outliers_in_a_row_ < params_.outliers_before_restart) return BallUpdate::outlier;
    start(t, point_m, r);
    return BallUpdate::restarted;
  }
  outliers_in_a_row_ = 0;
  // K = P Hᵀ S⁻¹ with H = [I 0]: the first three columns of P, solved against S.
  const Matrix63 ph = predicted.covariance.block<6, 3>(0, 0);
  const Matrix63 k = s_llt.solve(ph.transpose()).transpose();
  predicted.state.position_m += k.topRows<3>() * innovation;
  predicted.state.velocity_mps += k.bottomRows<3>() * innovation;
  Matrix36 h = Matrix36::Zero();
  h.leftCols<3>().setIdentity();
  const BallCovariance i_kh = BallCovariance::Identity() - k * h;
  predicted.covariance = i_kh * predicted.covariance * i_kh.transpose() + k * r * k.transpose();
  if (!finite(predicted)) {
    start(t, point_m, r);
    return BallUpdate::restarted;
  }
  estimate_ = predicted;
  return BallUpdate::accepted;
}

}  // namespace leadtime::models
