#pragma once

// Where to catch (docs/catching.md: the automatic catcher, the baseline of
// the assisted systems): the point where the predicted trajectory crosses
// the catching window — a vertical rectangle square to the room's x axis in
// front of the arm (thesis §4.0.1: 60×60 cm) — and when. Called again on
// every new estimate, so the arm is re-planned as the estimate improves.
// A trajectory that crosses the plane outside the window gives the nearest
// point of the window (flagged), so the arm still goes as close as it can.

#include <Eigen/Core>
#include <optional>

#include "shared/models/ball_filter.hpp"

namespace leadtime::models {

struct CatchWindow {
  double plane_x_m = 0.45;  // the can's plane at the arm's home pose
  double centre_y_m = -0.10;
  double centre_z_m = 1.35;
  double half_width_m = 0.30;
  double half_height_m = 0.30;
  double horizon_s = 3.0;  // no crossing predicted within this: none
};

struct CatchPoint {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  // in the window
  Eigen::Vector3d ball_velocity_mps = Eigen::Vector3d::Zero();  // the ball's there, for the can's aim
  double time_to_go_s = 0.0;  // from the estimate's time
  bool inside_window = false;  // false: the crossing was outside and this is the window's nearest point
  double miss_m = 0.0;         // how far outside
};

// Nothing for an invalid estimate, a ball flying away from the plane, or no
// crossing within the horizon. noexcept, no allocation.
[[nodiscard]] std::optional<CatchPoint> choose_catch_point(const BallFilterParams& filter, const CatchWindow& window,
                                                           const BallEstimate& estimate) noexcept;

}  // namespace leadtime::models
