#pragma once

// The thread a session's haptic loop runs on: 1 kHz by default, on absolute
// deadlines of the monotonic clock, SCHED_FIFO when the process may have it
// (one log line at start when not). It measures its own period and work per
// cycle and publishes them through the channels; the loop itself runs on the
// session's injected clock.

#include <atomic>
#include <chrono>
#include <memory>
#include <string>
#include <thread>

#include "server/haptics/haptic_channels.hpp"
#include "server/haptics/haptic_loop.hpp"
#include "server/haptics/loop_timing.hpp"
#include "shared/core/clock.hpp"

namespace leadtime::haptics {

struct HapticThreadOptions {
  double rate_hz = 1000.0;
  int realtime_priority = 80;  // SCHED_FIFO priority; 0: do not ask
  std::string name = "haptics";
};

class HapticThread {
 public:
  HapticThread(HapticLoop& loop, HapticChannels& channels, const Clock& clock, HapticThreadOptions options);
  ~HapticThread();
  HapticThread(const HapticThread&) = delete;
  HapticThread& operator=(const HapticThread&) = delete;

  void start();
  // Returns once the thread has finished its last cycle.
  void stop() noexcept;

  // |period − target| of every cycle so far, for the loop benchmark. Read only after stop().
  [[nodiscard]] const LoopHistogram& period_error() const noexcept { return *period_error_; }
  [[nodiscard]] const LoopHistogram& periods() const noexcept { return *periods_; }

 private:
  void run() noexcept;

  HapticLoop& loop_;
  HapticChannels& channels_;
  const Clock& clock_;
  HapticThreadOptions options_;
  std::atomic<bool> running_{false};
  std::thread thread_;
  // Allocated here, before the loop starts, so the loop never allocates.
  std::unique_ptr<LoopHistogram> periods_ = std::make_unique<LoopHistogram>();
  std::unique_ptr<LoopHistogram> durations_ = std::make_unique<LoopHistogram>();
  std::unique_ptr<LoopHistogram> period_error_ = std::make_unique<LoopHistogram>();
};

}  // namespace leadtime::haptics
