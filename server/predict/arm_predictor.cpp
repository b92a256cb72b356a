#include "server/predict/arm_predictor.hpp"

#include <algorithm>

namespace leadtime::predict {

using std::chrono::nanoseconds;

ArmPredictor::ArmPredictor(const models::ArmPlacement& placement, const models::ArmControllerParams& params,
                           nanoseconds model_time)
    : model_(placement, params), model_time_(model_time) {
  remember();
}

void ArmPredictor::advance_to(nanoseconds model_time) noexcept {
  if (model_time <= model_time_) return;
  if (model_time - model_time_ > max_catch_up) {
    model_time_ = model_time;
    remember();
    return;
  }
  while (model_time_ < model_time) {
    const nanoseconds dt = std::min(step, model_time - model_time_);
    model_.step(dt);
    model_time_ += dt;
    remember();
  }
}

void ArmPredictor::remember() noexcept {
  history_.push({model_time_, model_.state().q_rad});
}

std::optional<models::JointVector> ArmPredictor::model_at(nanoseconds t) const noexcept {
  if (history_.empty() || t < history_.oldest().time || t > history_.newest().time) return std::nullopt;
  // The first pose not before t: the history is in time order.
  std::size_t lo = 0;
  std::size_t hi = history_.size() - 1;
  while (lo < hi) {
    const std::size_t mid = (lo + hi) / 2;
    if (history_[mid].time < t) {
      lo = mid + 1;
    } else {
      hi = mid;
    }
  }
  const TimedPose& after = history_[lo];
  if (lo == 0 || after.time == t) return after.q_rad;
  const TimedPose& before = history_[lo - 1];
  const double f = std::chrono::duration<double>(t - before.time) / std::chrono::duration<double>(after.time - before.time);
  return models::JointVector(before.q_rad + f * (after.q_rad - before.q_rad));
}

bool ArmPredictor::on_measurement(nanoseconds measured_at, const models::JointVector& q_rad) noexcept {
  const auto then = model_at(measured_at);
  if (!then) return false;
  correction_rad_ = q_rad - *then;
  return true;
}

}  // namespace leadtime::predict
