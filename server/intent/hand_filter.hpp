#pragma once

// The velocity estimator of the endpoint predictor (thesis §4.4.2: "an EKF
// velocity estimator based on the MJ assumption"). An MJ reach is a quintic
// in time, so over the few samples a haptic or XR cycle spans its jerk
// changes slowly: the state per axis is position, velocity, acceleration and
// jerk, driven by white snap (the quintic's fourth derivative, which is what
// varies along an MJ). That model is linear, so the EKF's Jacobians are
// exact and it is a plain Kalman filter; and because all three axes share
// the dynamics and the measurement model, they share one 4×4 covariance.
// The jerk in the state is what lets the filter predict when the peak of
// tangential speed will come.
//
// Fixed-size Eigen types only: no allocation, safe in the haptic loop.

#include <Eigen/Core>

namespace leadtime::intent {

struct HandFilterParams {
  // σ of one position sample: a haptic device's 0.3 mm (an XR controller
  // is nearer 1.5 mm).
  double position_noise_m = 0.0003;
  // Power spectral density of the snap driving the model [(m/s⁴)²/Hz]:
  // larger follows sharper reaches, smaller smooths more. Chosen on
  // bench_intent's synthetic expert reaches (tests/bench/bench_intent.cpp):
  // at 1 kHz, 3·10⁶ keeps the time gain of 2·10⁵ and detects more of the
  // attempts 200 ms before impact; at an XR controller's 90 Hz, 3·10⁷
  // (EndpointPredictorParams::for_xr_controller()).
  double snap_psd = 3.0e6;
  double initial_velocity_sigma_mps = 1.0;
  double initial_acceleration_sigma_mps2 = 20.0;
  double initial_jerk_sigma_mps3 = 500.0;
};

// Rows: position [m], velocity [m/s], acceleration [m/s²], jerk [m/s³];
// columns: x, y, z.
struct HandState {
  Eigen::Matrix<double, 4, 3> rows = Eigen::Matrix<double, 4, 3>::Zero();

  [[nodiscard]] Eigen::Vector3d position_m() const noexcept { return rows.row(0).transpose(); }
  [[nodiscard]] Eigen::Vector3d velocity_mps() const noexcept { return rows.row(1).transpose(); }
  [[nodiscard]] Eigen::Vector3d acceleration_mps2() const noexcept { return rows.row(2).transpose(); }
  [[nodiscard]] Eigen::Vector3d jerk_mps3() const noexcept { return rows.row(3).transpose(); }
};

class HandFilter {
 public:
  explicit HandFilter(const HandFilterParams& params = {}) noexcept : params_(params) {}

  // Starts over at a measured position, at rest.
  void reset(const Eigen::Vector3d& position_m) noexcept;
  // Predicts dt_s (> 0) ahead and corrects with the measured position.
  void update(double dt_s, const Eigen::Vector3d& position_m) noexcept;

  [[nodiscard]] const HandState& state() const noexcept { return state_; }
  // The filter's own σ of each velocity component: how fast noise alone
  // makes the hand seem to move.
  [[nodiscard]] double velocity_sigma_mps() const noexcept;

 private:
  HandFilterParams params_;
  HandState state_;
  Eigen::Matrix4d covariance_ = Eigen::Matrix4d::Identity();
};

// The time from now until the tangential speed |v| peaks, by the filter's
// constant-jerk extrapolation of (v, a, j) — the first zero of v(h)·a(h) —
// if it comes within horizon_s; a negative value when the speed is not
// rising. The velocities may be a residual (the hand's minus earlier
// sub-movements').
[[nodiscard]] double time_to_speed_peak_s(const Eigen::Vector3d& velocity_mps, const Eigen::Vector3d& acceleration_mps2,
                                          const Eigen::Vector3d& jerk_mps3, double horizon_s) noexcept;

}  // namespace leadtime::intent
