#pragma once

// How good the driving prediction is, where the site tells the truth (a
// simulated robot's ground truth): every 10 ms the pose shown to the operator
// for the instant now + τv is logged; each true pose is compared with what
// was shown for its instant (interpolated between the logged ones), and the
// RMS of the distances is the session's `prediction_error`.

#include <chrono>
#include <cstddef>
#include <cstdint>

#include "server/predict/smith_predictor.hpp"
#include "shared/core/ring_buffer.hpp"
#include "shared/link/clock_sync.hpp"
#include "shared/protocol/wire.hpp"

namespace leadtime::server {

class PredictionMonitor {
 public:
  static constexpr std::size_t log_limit = 1024;  // 10 s of predictions every 10 ms
  static constexpr std::chrono::milliseconds log_period{10};

  explicit PredictionMonitor(std::chrono::nanoseconds start) noexcept : next_log_(start) {}

  // Every tick: the prediction shown now.
  void log(std::chrono::nanoseconds now, const predict::Prediction& p) noexcept;
  // A true pose, measured on the agent's clock.
  void on_truth(const link::ClockSync& sync, const wire::GroundTruth& truth) noexcept;

  [[nodiscard]] double rms_m() const noexcept;
  [[nodiscard]] std::uint64_t samples() const noexcept { return samples_; }

 private:
  struct Logged {
    std::chrono::nanoseconds time{0};
    predict::Pose2 pose;
  };

  RingBuffer<Logged, log_limit> log_;
  std::chrono::nanoseconds next_log_;
  double sum_sq_ = 0.0;
  std::uint64_t samples_ = 0;
};

}  // namespace leadtime::server
