#pragma once

// The ball's extended Kalman filter (thesis §4.0.1; docs/catching.md): state
// position and velocity, the ballistic model of eq. 2.13 (ballistics.hpp) as
// the process, triangulated 3D points as measurements. The remote site runs
// `BallFilter` on its stereo measurements and sends the whole estimate —
// state, covariance, time — and the server carries it forward with
// `predict_ball` alone, the same code without measurements, to draw the
// ball τv ahead and its trajectory's uncertainty (ball_funnel.hpp).
//
// Covariance propagation: each step of at most max_ballistic_step_s uses the
// Jacobian of the flight at the step's start, F ≈ I + A·dt + A²·dt²/2 with
// A = [0 I; 0 J], J = drag_jacobian, and adds white-acceleration process
// noise q·[dt³/3 dt²/2; dt²/2 dt] per axis. Updates use the Joseph form.
// Everything after construction is noexcept and allocation-free.

#include <Eigen/Core>
#include <chrono>
#include <cstdint>

#include "shared/models/ballistics.hpp"

namespace leadtime::models {

using BallCovariance = Eigen::Matrix<double, 6, 6>;  // [position; velocity]

struct BallEstimate {
  BallState state;
  BallCovariance covariance = BallCovariance::Identity();
  std::chrono::nanoseconds time{};  // when the estimate is for
  bool valid = false;               // false before the first measurement
};

struct BallFilterParams {
  BallisticsParams ballistics;
  // Spectral density of the unmodelled acceleration (spin, wind, a drag
  // coefficient that is a little off) [m²/s³]: 0.1 lets the estimate
  // drift by about 0.3 m/s² over a throw's second. Much larger and the
  // filter follows the measurement noise (1 m²/s³ gave 15 cm errors 0.5 s
  // ahead in ball_filter_test instead of 1–2 cm).
  double acceleration_noise_m2ps3 = 0.01;
  // The velocity's standard deviation when a track starts from one point [m/s].
  double initial_velocity_sigma_mps = 8.0;
  // A measurement more than this many standard deviations (Mahalanobis)
  // from the prediction is an outlier; this many in a row restart the track.
  double gate_sigma = 5.0;
  int outliers_before_restart = 4;
};

// Throws leadtime::Error naming the field for a non-finite or non-positive
// value where one must be positive.
void validate(const BallFilterParams& params);

// The estimate carried to `to` without measurements (also backwards, for
// small clock differences; the covariance then still grows). An invalid
// estimate is returned unchanged.
[[nodiscard]] BallEstimate predict_ball(const BallFilterParams& params, const BallEstimate& estimate,
                                        std::chrono::nanoseconds to) noexcept;

enum class BallUpdate : std::uint8_t {
  started,            // the first point of a track
  accepted,
  outlier,            // outside the gate; the estimate is unchanged
  restarted,          // too many outliers in a row: a new track from this point
  rejected_invalid,   // a non-finite point, or a covariance that is not positive definite
  rejected_old,       // older than the estimate
};

class BallFilter {
 public:
  explicit BallFilter(BallFilterParams params);  // validates

  // One triangulated point at time t, with its covariance [m²].
  [[nodiscard]] BallUpdate update(std::chrono::nanoseconds t, const Eigen::Vector3d& point_m,
                                  const Eigen::Matrix3d& point_covariance_m2) noexcept;

  void reset() noexcept;  // forget the track (the ball was lost)

  [[nodiscard]] const BallEstimate& estimate() const noexcept { return estimate_; }
  [[nodiscard]] const BallFilterParams& params() const noexcept { return params_; }

 private:
  void start(std::chrono::nanoseconds t, const Eigen::Vector3d& point_m, const Eigen::Matrix3d& r) noexcept;

  BallFilterParams params_;
  BallEstimate estimate_;
  int outliers_in_a_row_ = 0;
};

}  // namespace leadtime::models
