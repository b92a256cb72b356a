#include "server/predict/correction_channel.hpp"

#include <cmath>

#include "shared/models/diff_drive.hpp"

namespace leadtime::predict {

CorrectionChannel::CorrectionChannel(std::chrono::duration<double> time_constant) noexcept
    : time_constant_s_(time_constant.count()) {}

void CorrectionChannel::reset() noexcept {
  has_measurement_ = false;
  reference_ = target_ = filtered_ = Pose2{};
}

void CorrectionChannel::measure(const Pose2& upstream_at_measurement, const Pose2& measured) noexcept {
  target_.x_m = upstream_at_measurement.x_m - measured.x_m;
  target_.y_m = upstream_at_measurement.y_m - measured.y_m;
  target_.heading_rad = drive::wrap_angle(upstream_at_measurement.heading_rad - measured.heading_rad);
  if (has_measurement_) {
    // The filtered error was relative to the old reference; re-express it at
    // the new one so moving the reference along does not move the output.
    const double c = std::cos(-filtered_.heading_rad);
    const double s = std::sin(-filtered_.heading_rad);
    const double dx = upstream_at_measurement.x_m - reference_.x_m;
    const double dy = upstream_at_measurement.y_m - reference_.y_m;
    filtered_.x_m += dx - (c * dx - s * dy);
    filtered_.y_m += dy - (s * dx + c * dy);
  } else {
    // The first measurement is taken whole: there is nothing to smooth yet.
    filtered_ = target_;
  }
  reference_ = upstream_at_measurement;
  has_measurement_ = true;
}

void CorrectionChannel::step(std::chrono::duration<double> dt) noexcept {
  if (!has_measurement_ || !(dt.count() > 0.0)) return;
  const double alpha = time_constant_s_ > 0.0 ? 1.0 - std::exp(-dt.count() / time_constant_s_) : 1.0;
  filtered_.x_m += alpha * (target_.x_m - filtered_.x_m);
  filtered_.y_m += alpha * (target_.y_m - filtered_.y_m);
  filtered_.heading_rad += alpha * drive::wrap_angle(target_.heading_rad - filtered_.heading_rad);
}

Pose2 CorrectionChannel::apply(const Pose2& upstream_now) const noexcept {
  if (!has_measurement_) return upstream_now;
  const double c = std::cos(-filtered_.heading_rad);
  const double s = std::sin(-filtered_.heading_rad);
  const double dx = upstream_now.x_m - reference_.x_m;
  const double dy = upstream_now.y_m - reference_.y_m;
  return Pose2{reference_.x_m - filtered_.x_m + c * dx - s * dy,
               reference_.y_m - filtered_.y_m + s * dx + c * dy,
               drive::wrap_angle(upstream_now.heading_rad - filtered_.heading_rad)};
}

}  // namespace leadtime::predict
