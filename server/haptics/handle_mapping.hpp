#pragma once

// The handle ↔ command mapping of thesis eq. 3.1: speed on the handle's y
// axis (positive away from the operator), curvature on its x axis (positive
// to the operator's right, hence the minus sign: curvature is positive
// turning left). z is locked for driving.
//   x = −kκ κ,   y = kv v

#include <algorithm>

#include "shared/models/diff_drive.hpp"

namespace leadtime::haptics {

// A point in the handle's plane [m], device coordinates.
struct HandlePoint {
  double x_m = 0.0;
  double y_m = 0.0;
};

struct HandleMapping {
  double speed_scale_m_per_mps = 0.05;        // kv: handle y [m] per robot speed [m/s]
  double curvature_scale_m_per_inv_m = 0.01;  // kκ: handle x [m] per path curvature [1/m]

  [[nodiscard]] HandlePoint to_handle(double speed_mps, double curvature_per_m) const noexcept {
    return {-curvature_scale_m_per_inv_m * curvature_per_m, speed_scale_m_per_mps * speed_mps};
  }
  [[nodiscard]] HandlePoint to_handle(const drive::Command& c) const noexcept {
    return to_handle(c.speed_mps, c.curvature_per_m);
  }
  // The inverse of eq. 3.1, clamped to the robot's limits.
  [[nodiscard]] drive::Command to_command(const HandlePoint& h, const drive::Params& limits) const noexcept {
    drive::Command c;
    c.speed_mps = std::clamp(h.y_m / speed_scale_m_per_mps, -limits.max_speed_mps, limits.max_speed_mps);
    c.curvature_per_m = std::clamp(-h.x_m / curvature_scale_m_per_inv_m, -limits.max_curvature_per_m,
                                   limits.max_curvature_per_m);
    return c;
  }
};

}  // namespace leadtime::haptics
