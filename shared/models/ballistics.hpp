#pragma once

// A thrown ball's flight (thesis eq. 2.13): r̈ = −ṙ·|ṙ|·α + g, with α the
// coefficient of air drag [1/m] and g gravity. One pure function steps it
// (classic fourth-order Runge–Kutta); the launcher's simulation, the
// agent's filter and the server's forward prediction all call it.
//
// Frame: the catching room's floor frame (x forward from the arm towards the
// launcher, y left, z up), metres and seconds.

#include <Eigen/Core>

namespace leadtime::models {

struct BallisticsParams {
  // A tennis-sized ball (6.7 cm, 57 g, drag coefficient 0.55) in air:
  // α = ρ·Cd·A / (2m) ≈ 0.020 1/m.
  double drag_per_m = 0.020;
  Eigen::Vector3d gravity_mps2 = Eigen::Vector3d(0.0, 0.0, -9.81);
};

struct BallState {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();
};

// The largest step `propagate` takes: at 5 ms the fourth-order error over a
// 1 s, 10 m/s flight stays far under a micrometre (ballistics_test).
inline constexpr double max_ballistic_step_s = 0.005;

[[nodiscard]] Eigen::Vector3d ball_acceleration(const BallisticsParams& params,
                                                const Eigen::Vector3d& velocity_mps) noexcept;

// One Runge–Kutta step of dt_s.
[[nodiscard]] BallState ballistic_step(const BallisticsParams& params, const BallState& state, double dt_s) noexcept;

// The state duration_s later (negative: earlier), in equal steps of at most
// max_step_s.
[[nodiscard]] BallState propagate(const BallisticsParams& params, const BallState& state, double duration_s,
                                  double max_step_s = max_ballistic_step_s) noexcept;

// d(acceleration)/d(velocity): −α(|v|·I + v·vᵀ/|v|); zero drag at rest.
[[nodiscard]] Eigen::Matrix3d drag_jacobian(const BallisticsParams& params,
                                            const Eigen::Vector3d& velocity_mps) noexcept;

}  // namespace leadtime::models
