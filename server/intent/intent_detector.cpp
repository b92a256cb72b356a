#include "server/intent/intent_detector.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "shared/core/error.hpp"

namespace leadtime::intent {

TrajectoryProximity closest_approach(std::span<const TimedPoint> trajectory, const Eigen::Vector3d& point_m,
                                     double now_s) noexcept {
  TrajectoryProximity best;
  if (trajectory.size() < 2 || !point_m.allFinite() || trajectory.back().time_s < now_s) return best;

  // The first segment that ends after now, cut at now.
  std::size_t i = 1;
  while (i < trajectory.size() && trajectory[i].time_s < now_s) ++i;
  const auto at = [&](std::size_t k, double t) -> Eigen::Vector3d {
    const TimedPoint& a = trajectory[k - 1];
    const TimedPoint& b = trajectory[k];
    const double span = b.time_s - a.time_s;
    const double f = span > 0.0 ? std::clamp((t - a.time_s) / span, 0.0, 1.0) : 1.0;
    return a.position_m + f * (b.position_m - a.position_m);
  };
  double seg_start_t = std::max(now_s, trajectory[i - 1].time_s);
  Eigen::Vector3d seg_start = at(i, seg_start_t);
  double travelled = 0.0;
  for (; i < trajectory.size(); ++i) {
    const Eigen::Vector3d seg_end = trajectory[i].position_m;
    const double seg_end_t = trajectory[i].time_s;
    const Eigen::Vector3d d = seg_end - seg_start;
    const double len2 = d.squaredNorm();
    const double f = len2 > 0.0 ? std::clamp((point_m - seg_start).dot(d) / len2, 0.0, 1.0) : 0.0;
    const Eigen::Vector3d q = seg_start + f * d;
    const double dist = (point_m - q).norm();
    if (!best.valid || dist < best.distance_m) {
      best.valid = true;
      best.distance_m = dist;
      best.closest_m = q;
      best.closest_time_s = seg_start_t + f * (seg_end_t - seg_start_t);
      best.remaining_distance_m = travelled + f * std::sqrt(len2);
      best.remaining_time_s = best.closest_time_s - now_s;
    }
    travelled += std::sqrt(len2);
    seg_start = seg_end;
    seg_start_t = seg_end_t;
  }
  return best;
}

void validate(const IntentParams& params) {
  if (!(params.threshold_m > 0.0) || !std::isfinite(params.threshold_m))
    throw Error("intent detector: threshold_m must be a finite distance > 0 (got " +
                std::to_string(params.threshold_m) + ")");
}

IntentDetector::IntentDetector(const IntentParams& params) : params_(params) {
  validate(params_);
}

IntentDecision IntentDetector::update(const EndpointPrediction& prediction, std::span<const TimedPoint> trajectory,
                                      double now_s) noexcept {
  decision_.now = TrajectoryProximity{};
  if (!prediction.available()) return decision_;
  decision_.now = closest_approach(trajectory, prediction.endpoint_m, now_s);
  if (!decision_.catch_attempt && decision_.now.valid && decision_.now.distance_m <= params_.threshold_m) {
    decision_.catch_attempt = true;
    decision_.detected_at_s = now_s;
    decision_.at_detection = decision_.now;
  }
  return decision_;
}

}  // namespace leadtime::intent
