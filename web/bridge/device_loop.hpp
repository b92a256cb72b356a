#pragma once

// The bridge's real-time thread: one BridgeCore cycle per period (default
// 1 kHz) on absolute CLOCK_MONOTONIC deadlines (clock_nanosleep), at
// SCHED_FIFO priority when allowed. It neither locks, allocates nor does I/O
// besides the device's own: device frames go out through the SPSC ring, the
// newest handle frame comes in through the mailbox, and every status
// interval it publishes a summary of its own timing for the main thread.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>


#include "web/bridge/bridge_client.hpp"
#include "web/bridge/bridge_core.hpp"
#include "shared/concurrency/latest_value.hpp"
#include "shared/core/histogram.hpp"

namespace leadtime::bridge {

struct LoopConfig {
  double rate_hz = 1000.0;
  int realtime_priority = 80;  // SCHED_FIFO priority 1..99; 0 leaves the scheduler alone
  std::chrono::nanoseconds status_interval{std::chrono::seconds(2)};
};

// What the loop did over one status interval (counters are totals so far).
struct LoopSummary {
  LoopSummary() noexcept = default;  // a mailbox value
  std::uint64_t window = 0;  // 1, 2, …; 0: none yet
  std::chrono::nanoseconds window_length{0};
  std::uint64_t window_cycles = 0;
  double rate_hz = 0.0;          // cycles per second over the window
  HistogramSummary period;       // from one cycle's start to the next
  HistogramSummary busy;        // one cycle's work
  HistogramSummary round_trip;    // device frame made → its handle frame arrived
  std::uint64_t overruns = 0;    // deadlines missed by more than 4 periods, schedule reset
  std::uint64_t queue_full = 0;  // device frames the ring had no room for
  CoreCounters counters;
  ForceState state = ForceState::disconnected;  // in the window's last cycle
  double force_n = 0.0;                        // magnitude, last cycle
  bool engaged = false;
};

class DeviceLoop {
 public:
  // Throws leadtime::Error for a rate outside 50..10000 Hz, a priority
  // outside 0..99, or a stale timeout that with one period exceeds 10 ms.
  DeviceLoop(BridgeCore& core, LoopConfig config, DeviceFrameRing& outgoing, HandleMailbox& incoming,
             const std::atomic<bool>& connected);

  // Asks for SCHED_FIFO for the calling thread; returns a line to log if it
  // could not be had (empty when it was, or when the priority is 0).
  [[nodiscard]] std::string enter_realtime() const;

  // Runs cycles on the calling thread until `stop` is set, then renders zero force.
  void run(const std::atomic<bool>& stop) noexcept;

  // One cycle at `now` (what run() does between sleeps; tests call it on a virtual clock).
  void cycle(std::chrono::nanoseconds now) noexcept;

  // Reader: the main thread.
  [[nodiscard]] concurrency::LatestValue<LoopSummary>& summaries() noexcept { return summaries_; }
  [[nodiscard]] std::chrono::nanoseconds period() const noexcept { return period_; }

 private:
  void close_window(std::chrono::nanoseconds now) noexcept;

  BridgeCore& core_;
  LoopConfig config_;
  DeviceFrameRing& outgoing_;
  HandleMailbox& incoming_;
  const std::atomic<bool>& connected_;
  std::chrono::nanoseconds period_;
  bool started_ = false;
  std::chrono::nanoseconds last_start_{0};
  std::chrono::nanoseconds window_start_{0};
  std::uint64_t window_cycles_ = 0;
  // 1 µs bins up to 20 ms; on the heap (80 kB each), allocated here, before the loop runs.
  using DurationHistogram = Histogram<LinearBins<0, 1000, 20'001>>;
  std::unique_ptr<DurationHistogram> period_hist_ = std::make_unique<DurationHistogram>();
  std::unique_ptr<DurationHistogram> busy_hist_ = std::make_unique<DurationHistogram>();
  std::unique_ptr<DurationHistogram> rtt_hist_ = std::make_unique<DurationHistogram>();
  LoopSummary current_;
  concurrency::LatestValue<LoopSummary> summaries_;
};

}  // namespace leadtime::bridge
