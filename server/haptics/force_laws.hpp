#pragma once

// The driving force laws of thesis §3.2 on the handle's plane (device
// coordinates, newtons):
//   F_spring = −kF ∘ (handle − map(v_sim, κ_sim))     eq. 3.2, with eq. 3.1's
//              map, so the rest point is (−kκ κ_sim, kv v_sim)
//   F_damp   = −k_damp · handle velocity
//   F_zero   = −k_zero · handle                      (a weak pull to standstill)
//   F_handle = F_spring + F_damp + F_zero (+ F_obstacle, eq. 3.9)
// In rotate-on-the-spot mode (§3.5) the x axis commands turn rate instead of
// curvature, and the spring holds y at zero speed.

#include <Eigen/Core>

#include "server/haptics/handle_mapping.hpp"
#include "shared/models/diff_drive.hpp"

namespace leadtime::haptics {

struct DrivingForceParams {
  double spring_x_n_per_m = 150.0;   // kFκ
  double spring_y_n_per_m = 150.0;   // kFv
  double damping_n_s_per_m = 3.0;    // k_damp
  double zero_pull_n_per_m = 15.0;   // k_zero
  // Rotate-on-the-spot: handle x [m] per turn rate [rad/s], and the speed below
  // which the robot counts as stopped so the mode may be entered.
  double turn_rate_scale_m_per_radps = 0.02;
  double rotate_entry_speed_mps = 0.05;
};

// The robot's state as the handle feels it: predicted speed, and the path
// curvature (or, rotating, turn rate) the spring attaches to.
struct FeltState {
  double speed_mps = 0.0;
  double curvature_per_m = 0.0;
  double turn_rate_radps = 0.0;
};

struct DrivingForces {
  Eigen::Vector2d spring = Eigen::Vector2d::Zero();
  Eigen::Vector2d damping = Eigen::Vector2d::Zero();
  Eigen::Vector2d zero_pull = Eigen::Vector2d::Zero();
  [[nodiscard]] Eigen::Vector2d total() const noexcept { return spring + damping + zero_pull; }
};

// The point of the handle plane that commands exactly `felt` (eq. 3.1), or in
// rotate mode its turn rate at zero speed.
[[nodiscard]] Eigen::Vector2d rest_point(const DrivingForceParams& p, const HandleMapping& m, const FeltState& felt,
                                         bool rotate_mode) noexcept;

[[nodiscard]] DrivingForces driving_forces(const DrivingForceParams& p, const HandleMapping& m,
                                           const Eigen::Vector2d& handle_m, const Eigen::Vector2d& handle_velocity_mps,
                                           const FeltState& felt, bool rotate_mode) noexcept;

// The command the handle gives: eq. 3.1 inverted, or a turn on the spot.
[[nodiscard]] drive::Command handle_command(const DrivingForceParams& p, const HandleMapping& m,
                                            const drive::Params& limits, const Eigen::Vector2d& handle_m,
                                            bool rotate_mode) noexcept;

// Path curvature of the predicted motion, which speed alone cannot give near
// standstill (§3.2): an average weighted exponentially by distance travelled,
// with a weak pull toward the commanded curvature so it can change at rest.
class CurvatureFilter {
 public:
  struct Params {
    double distance_constant_m = 0.05;     // the path length the average spans
    double command_pull_per_s = 2.0;       // toward the command, at any speed
    double min_speed_mps = 0.02;           // below this ω/v says nothing
  };
  explicit CurvatureFilter(Params p) noexcept : p_(p) {}
  CurvatureFilter() noexcept : CurvatureFilter(Params{}) {}

  // One step of `dt_s` with the predicted speed and turn rate, and the command.
  double update(double speed_mps, double turn_rate_radps, double commanded_curvature_per_m, double dt_s) noexcept;
  [[nodiscard]] double value() const noexcept { return curvature_; }
  void reset(double curvature_per_m = 0.0) noexcept { curvature_ = curvature_per_m; }

 private:
  Params p_;
  double curvature_ = 0.0;
};

}  // namespace leadtime::haptics
