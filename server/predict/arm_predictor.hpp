#pragma once

// The catching arm's Smith predictor (docs/catching.md; thesis §4.2): the
// server runs the arm's own controller (shared/models/arm_controller.hpp, the
// code the agent runs on the arm) on a model of the arm τv ahead of real
// time. A command issued now is executed by the agent τv later, so it is
// applied to the model now. Each measured pose is compared with the model's
// pose of the instant it was measured, and that error is added to the
// model's present:
//   q_predicted(now + τv) = q_model(now + τv) + (q_measured(tm) − q_model(tm))
// Fixed-size history: advancing and correcting never allocate.

#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <optional>

#include "shared/core/ring_buffer.hpp"
#include "shared/models/arm_controller.hpp"

namespace leadtime::predict {

class ArmPredictor {
 public:
  // The model's poses kept for comparing measurements: about 8 s at the 1 ms
  // step, more than τv + the measurement's way back ever is.
  static constexpr std::size_t history_limit = 8192;
  // Longer gaps (a stalled thread, a clock stepped) are not simulated step
  // by step: the model jumps, holding its pose.
  static constexpr std::chrono::nanoseconds max_catch_up{std::chrono::seconds(1)};
  static constexpr std::chrono::nanoseconds step{std::chrono::milliseconds(1)};

  // The model at the arm's home pose, for the instant `model_time`. Throws
  // leadtime::Error (as ArmController does) for an arm the IK cannot serve.
  ArmPredictor(const models::ArmPlacement& placement, const models::ArmControllerParams& params,
               std::chrono::nanoseconds model_time);

  // Runs the model up to `model_time` (now + τv) in steps of at most 1 ms;
  // an earlier time (τv shrank) holds the model until real time catches up.
  void advance_to(std::chrono::nanoseconds model_time) noexcept;

  // A command the agent will execute at the model's present instant.
  void command(models::ArmControl control, const Eigen::Vector3d& base_target_room_m) noexcept {
    model_.command(control, base_target_room_m);
  }
  // The ball as the model will see it (room frame, at the model's instant).
  void on_ball_estimate(const models::BallEstimate& estimate_room) noexcept { model_.on_ball_estimate(estimate_room); }
  // A throw is over: the model forgets its catch point, as the agent does.
  void clear_catch() noexcept { model_.clear_catch(); }

  // The arm measured at `measured_at` (server clock). False (and ignored)
  // when that instant is outside the model's history.
  [[nodiscard]] bool on_measurement(std::chrono::nanoseconds measured_at, const models::JointVector& q_rad) noexcept;

  // The model's pose at a past instant (interpolated), if still in history.
  [[nodiscard]] std::optional<models::JointVector> model_at(std::chrono::nanoseconds t) const noexcept;

  // q_model(now + τv) + δ: the arm as it will be when a command sent now runs.
  [[nodiscard]] models::JointVector predicted_rad() const noexcept { return model_.state().q_rad + correction_rad_; }
  [[nodiscard]] const models::JointVector& correction_rad() const noexcept { return correction_rad_; }
  [[nodiscard]] std::chrono::nanoseconds model_time() const noexcept { return model_time_; }
  [[nodiscard]] const models::ArmController& model() const noexcept { return model_; }

 private:
  struct TimedPose {
    std::chrono::nanoseconds time{0};
    models::JointVector q_rad = models::JointVector::Zero();
  };

  void remember() noexcept;

  models::ArmController model_;
  std::chrono::nanoseconds model_time_;
  models::JointVector correction_rad_ = models::JointVector::Zero();
  RingBuffer<TimedPose, history_limit> history_;
};

}  // namespace leadtime::predict
