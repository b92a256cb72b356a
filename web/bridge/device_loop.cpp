#include "web/bridge/device_loop.hpp"

#include <pthread.h>
#include <sched.h>
#include <time.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "web/bridge/monotonic_clock.hpp"
#include "shared/core/error.hpp"

namespace leadtime::bridge {
namespace {

using std::chrono::nanoseconds;

constexpr double min_rate_hz = 50.0;
constexpr double max_rate_hz = 10000.0;
constexpr int max_periods_behind = 4;

timespec to_timespec(nanoseconds t) noexcept {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(t.count() / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(t.count() % 1'000'000'000);
  return ts;
}

std::string ms_text(nanoseconds t) {
  char out[32];
  std::snprintf(out, sizeof out, "%.3g ms", std::chrono::duration<double, std::milli>(t).count());
  return out;
}

}  // namespace

DeviceLoop::DeviceLoop(BridgeCore& core, LoopConfig config, DeviceFrameRing& outgoing, HandleMailbox& incoming,
                       const std::atomic<bool>& connected)
    : core_(core), config_(config), outgoing_(outgoing), incoming_(incoming), connected_(connected) {
  if (!std::isfinite(config_.rate_hz) || config_.rate_hz < min_rate_hz || config_.rate_hz > max_rate_hz) {
    throw Error("--rate-hz " + std::to_string(config_.rate_hz) + ": must be from 50 to 10000");
  }
  if (config_.realtime_priority < 0 || config_.realtime_priority > 99) {
    throw Error("--realtime-priority " + std::to_string(config_.realtime_priority) + ": must be from 0 (off) to 99");
  }
  if (config_.status_interval <= nanoseconds{0}) throw Error("--status-interval-s: must be positive");
  period_ = nanoseconds{static_cast<std::int64_t>(std::llround(1e9 / config_.rate_hz))};
  // The stale rule is checked once per cycle, so force can outlive the
  // server by the timeout plus one period; that must stay within 10 ms.
  if (core_.stale_timeout() + period_ > max_stale_timeout) {
    throw Error("--stale-timeout-ms " + ms_text(core_.stale_timeout()) + " plus one period at --rate-hz (" +
                ms_text(period_) + ") exceeds 10 ms: force would outlive a lost server too long");
  }
}

std::string DeviceLoop::enter_realtime() const {
  if (config_.realtime_priority == 0) return {};
  sched_param param{};
  param.sched_priority = config_.realtime_priority;
  const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
  if (rc == 0) return {};
  return "SCHED_FIFO priority " + std::to_string(config_.realtime_priority) + " not granted (" +
         std::strerror(rc) + "); the device loop runs at normal priority (run as root or grant CAP_SYS_NICE / an "
         "rtprio limit, or pass --realtime-priority 0 to stop asking)";
}

void DeviceLoop::cycle(nanoseconds now) noexcept {
  if (!started_) {
    started_ = true;
    window_start_ = now;
  } else {
    period_hist_->add(now - last_start_);
  }
  last_start_ = now;

  const Cycle c = core_.step(now, incoming_.latest(), connected_.load(std::memory_order_acquire));
  if (!outgoing_.try_push(c.device_frame)) ++current_.queue_full;
  if (c.round_trip) rtt_hist_->add(*c.round_trip);
  ++window_cycles_;
  current_.state = c.force.state;
  current_.force_n = c.force.force_n.norm();
  current_.engaged = c.device.engaged;

  if (now - window_start_ >= config_.status_interval) close_window(now);
}

void DeviceLoop::close_window(nanoseconds now) noexcept {
  current_.window += 1;
  current_.window_length = now - window_start_;
  current_.window_cycles = window_cycles_;
  const double length_s = std::chrono::duration<double>(current_.window_length).count();
  current_.rate_hz = length_s > 0.0 ? static_cast<double>(window_cycles_ - 1) / length_s : 0.0;
  current_.period = period_hist_->summary();
  current_.busy = busy_hist_->summary();
  current_.round_trip = rtt_hist_->summary();
  current_.counters = core_.counters();
  summaries_.publish(current_);
  period_hist_->clear();
  busy_hist_->clear();
  rtt_hist_->clear();
  window_start_ = now;
  // This cycle closes one window and opens the next.
  window_cycles_ = 1;
}

void DeviceLoop::run(const std::atomic<bool>& stop) noexcept {
  nanoseconds deadline = monotonic_now();
  while (!stop.load(std::memory_order_acquire)) {
    const nanoseconds start = monotonic_now();
    cycle(start);
    busy_hist_->add(monotonic_now() - start);
    deadline += period_;
    const nanoseconds after = monotonic_now();
    if (after > deadline + max_periods_behind * period_) {
      // Stalled (suspended, starved): resume the rate instead of bursting to catch up.
      ++current_.overruns;
      deadline = after + period_;
    }
    const timespec ts = to_timespec(deadline);
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    }
  }
  core_.release();
}

}  // namespace leadtime::bridge
