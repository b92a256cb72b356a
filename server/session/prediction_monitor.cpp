#include "server/session/prediction_monitor.hpp"

#include <cmath>

namespace leadtime::server {

using std::chrono::nanoseconds;

void PredictionMonitor::log(nanoseconds now, const predict::Prediction& p) noexcept {
  if (now < next_log_) return;
  log_.push({p.time, {p.corrected.x_m, p.corrected.y_m, p.corrected.heading_rad}});
  next_log_ += log_period;
  if (next_log_ < now) next_log_ = now + log_period;
}

void PredictionMonitor::on_truth(const link::ClockSync& sync, const wire::GroundTruth& g) noexcept {
  if (!sync.synced() || log_.empty()) return;
  // What did we show for that instant? Interpolated between the logged predictions around it.
  const nanoseconds t = sync.to_server(g.measured_at);
  const Logged* before = nullptr;
  const Logged* after = nullptr;
  for (std::size_t i = 0; i < log_.size(); ++i) {
    const Logged& p = log_[i];
    if (p.time <= t) before = &p;
    if (p.time >= t) {
      after = &p;
      break;
    }
  }
  if (before == nullptr || after == nullptr || after->time - before->time > 2 * log_period) return;
  const double f = after->time > before->time ? std::chrono::duration<double>(t - before->time) /
                                                    std::chrono::duration<double>(after->time - before->time)
                                              : 0.0;
  const double x = before->pose.x_m + f * (after->pose.x_m - before->pose.x_m);
  const double y = before->pose.y_m + f * (after->pose.y_m - before->pose.y_m);
  const double e = std::hypot(x - g.x_m, y - g.y_m);
  sum_sq_ += e * e;
  ++samples_;
}

double PredictionMonitor::rms_m() const noexcept {
  return samples_ > 0 ? std::sqrt(sum_sq_ / static_cast<double>(samples_)) : 0.0;
}

}  // namespace leadtime::server
