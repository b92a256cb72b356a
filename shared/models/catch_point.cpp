#include "shared/models/catch_point.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace leadtime::models {

std::optional<CatchPoint> choose_catch_point(const BallFilterParams& filter, const CatchWindow& window,
                                             const BallEstimate& estimate) noexcept {
  if (!estimate.valid || !estimate.state.position_m.allFinite() || !estimate.state.velocity_mps.allFinite()) {
    return std::nullopt;
  }
  BallState s = estimate.state;
  if (s.position_m.x() <= window.plane_x_m || s.velocity_mps.x() >= 0.0) return std::nullopt;
  const double dt = max_ballistic_step_s;
  for (double t = 0.0; t < window.horizon_s; t += dt) {
    const BallState next = ballistic_step(filter.ballistics, s, dt);
    if (next.position_m.x() <= window.plane_x_m) {
      const double f = (s.position_m.x() - window.plane_x_m) / (s.position_m.x() - next.position_m.x());
      const Eigen::Vector3d hit = s.position_m + f * (next.position_m - s.position_m);
      CatchPoint point;
      point.time_to_go_s = t + f * dt;
      point.ball_velocity_mps = s.velocity_mps + f * (next.velocity_mps - s.velocity_mps);
      point.position_m = Eigen::Vector3d(
          window.plane_x_m,
          std::clamp(hit.y(), window.centre_y_m - window.half_width_m, window.centre_y_m + window.half_width_m),
          std::clamp(hit.z(), window.centre_z_m - window.half_height_m, window.centre_z_m + window.half_height_m));
      point.miss_m = (point.position_m - hit).norm();
      point.inside_window = point.miss_m == 0.0;
      return point;
    }
    s = next;
  }
  return std::nullopt;
}

}  // namespace leadtime::models
