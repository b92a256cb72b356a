#include "server/session/assistance.hpp"

#include <algorithm>
#include <span>

#include "shared/core/error.hpp"

namespace leadtime::server {

using std::chrono::nanoseconds;

std::optional<AssistSystem> assist_system(std::string_view name) noexcept {
  if (name == "A") return AssistSystem::A;
  if (name == "B") return AssistSystem::B;
  if (name == "C") return AssistSystem::C;
  if (name == "D") return AssistSystem::D;
  return std::nullopt;
}

std::string_view to_string(AssistSystem s) noexcept {
  switch (s) {
    case AssistSystem::A: return "A";
    case AssistSystem::B: return "B";
    case AssistSystem::C: return "C";
    case AssistSystem::D: return "D";
  }
  return "A";
}

HandInput hand_input_of(std::string_view source) noexcept { return source == "xr" ? HandInput::xr : HandInput::device; }

std::string_view to_string(HandInput input) noexcept { return input == HandInput::xr ? "xr" : "device"; }

Assistance::Assistance(const AssistanceParams& params, const models::BallFilterParams& ball, nanoseconds start)
    : params_(params),
      ball_params_(ball),
      start_(start),
      predictor_(params.predictor),
      xr_predictor_(params.xr_predictor),
      detector_(params.intent) {
  if (params_.trajectory_points < 2 || params_.trajectory_points > trajectory_.size()) {
    throw Error("assistance: trajectory_points must be 2 to " + std::to_string(trajectory_.size()));
  }
  if (params_.trajectory_step <= nanoseconds(0)) throw Error("assistance: trajectory_step must be positive");
}

double Assistance::seconds(nanoseconds t) const noexcept { return std::chrono::duration<double>(t - start_).count(); }

std::optional<CatchAttempt> Assistance::on_target(nanoseconds now, const Eigen::Vector3d& target_m,
                                                  HandInput input) noexcept {
  ++view_.targets;
  intent::EndpointPredictor& predictor = input == HandInput::xr ? xr_predictor_ : predictor_;
  if (input != view_.input) {
    predictor.reset();  // its samples, if any, are from before the other input's
    view_.input = input;
  }
  view_.prediction = predictor.update(intent::HandSample{seconds(now), target_m});
  if (!view_.prediction.sample_accepted) ++view_.refused;
  if (!ball_in_flight_ || trajectory_size_ < 2 || view_.catch_attempt) return std::nullopt;
  // A hand at rest since before this throw was first measured has made no reach for it: where
  // it rests is no predicted input (thesis §4.6: C engages on a prediction of the operator's
  // motion), however near the ball's path it is held.
  if (view_.prediction.phase == intent::MotionPhase::idle && view_.prediction.end_time_s < throw_seen_s_)
    return std::nullopt;
  intent::EndpointPrediction at_rim = view_.prediction;
  at_rim.endpoint_m += rim_offset_m_;
  const intent::IntentDecision d = detector_.update(at_rim, std::span(trajectory_.data(), trajectory_size_), seconds(now));
  if (!d.catch_attempt) return std::nullopt;
  view_.catch_attempt = true;
  view_.detected_at = now;
  if (takes_over()) {
    view_.in_control = true;
    ++view_.takeovers;
    passed_at_s_ = d.at_detection.closest_time_s;
    release_at_s_ = passed_at_s_ + std::chrono::duration<double>(params_.release_after).count();
  }
  view_.remaining_ball_m = d.at_detection.remaining_distance_m;
  view_.remaining_ball_s = d.at_detection.remaining_time_s;
  return CatchAttempt{now, view_.prediction.endpoint_m, d.at_detection.distance_m, d.at_detection.remaining_distance_m,
                      d.at_detection.remaining_time_s};
}

void Assistance::on_ball(const models::BallEstimate& estimate, bool in_flight, std::uint32_t throw_number) noexcept {
  if (throw_number != throw_number_) {
    throw_number_ = throw_number;
    throw_seen_s_ = seconds(estimate.time);
    detector_.reset();
    view_.catch_attempt = false;
    release();
  }
  ball_in_flight_ = in_flight && estimate.valid;
  trajectory_size_ = 0;
  if (!ball_in_flight_) {
    release();
    return;
  }
  for (std::size_t k = 0; k < params_.trajectory_points; ++k) {
    const nanoseconds t = estimate.time + static_cast<std::int64_t>(k) * params_.trajectory_step;
    trajectory_[k] = intent::TimedPoint{seconds(t), models::predict_ball(ball_params_, estimate, t).state.position_m};
  }
  trajectory_size_ = params_.trajectory_points;
}

std::optional<Eigen::Vector3d> Assistance::takeover_point(nanoseconds now, const Eigen::Vector3d& rim_m) noexcept {
  if (!view_.in_control) return std::nullopt;
  const double t = seconds(now);
  if (t > release_at_s_ || trajectory_size_ < 2) {
    release();
    return std::nullopt;
  }
  const intent::TrajectoryProximity p = intent::closest_approach(std::span(trajectory_.data(), trajectory_size_), rim_m, t);
  // The ball past the can: its path's nearest point to the rim is where the ball already is.
  if (!p.valid || (p.remaining_time_s <= 1e-3 && t >= passed_at_s_)) {
    release();
    return std::nullopt;
  }
  return p.closest_m;
}

Eigen::Vector3d Assistance::setpoint(const Eigen::Vector3d& target_m) const noexcept {
  if (view_.system == AssistSystem::B && view_.prediction.available()) return view_.prediction.endpoint_m;
  return target_m;
}

}  // namespace leadtime::server
