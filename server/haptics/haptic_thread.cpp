#include "server/haptics/haptic_thread.hpp"

#include <pthread.h>
#include <sched.h>
#include <time.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <spdlog/spdlog.h>

namespace leadtime::haptics {

namespace {

using std::chrono::nanoseconds;

nanoseconds monotonic_now() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return std::chrono::seconds(ts.tv_sec) + nanoseconds(ts.tv_nsec);
}

void sleep_until(nanoseconds deadline) noexcept {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(deadline.count() / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(deadline.count() % 1'000'000'000);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

}  // namespace

HapticThread::HapticThread(HapticLoop& loop, HapticChannels& channels, const Clock& clock, HapticThreadOptions options)
    : loop_(loop), channels_(channels), clock_(clock), options_(std::move(options)) {}

HapticThread::~HapticThread() { stop(); }

void HapticThread::start() {
  if (running_.exchange(true)) return;
  thread_ = std::thread([this] { run(); });
}

void HapticThread::stop() noexcept {
  running_.store(false, std::memory_order_release);
  if (thread_.joinable()) thread_.join();
}

void HapticThread::run() noexcept {
  // Set-up, before the first cycle: the only place this thread may log.
  bool realtime = false;
  if (options_.realtime_priority > 0) {
    sched_param param{};
    param.sched_priority = options_.realtime_priority;
    const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
    realtime = rc == 0;
    if (!realtime) {
      spdlog::warn("{}: real-time scheduling (SCHED_FIFO {}) not permitted ({}); running at normal priority",
                   options_.name, options_.realtime_priority, std::strerror(rc));
    }
  }
  const auto period = std::chrono::duration_cast<nanoseconds>(std::chrono::duration<double>(1.0 / options_.rate_hz));
  constexpr nanoseconds publish_period = std::chrono::milliseconds(100);
  LoopStatistics stats;
  stats.realtime = realtime;
  stats.running = true;
  nanoseconds deadline = monotonic_now();
  nanoseconds last_start = deadline;
  nanoseconds next_publish = deadline + publish_period;
  nanoseconds second_start = deadline;
  std::uint64_t cycles_this_second = 0;
  bool first = true;
  while (running_.load(std::memory_order_acquire)) {
    const nanoseconds start = monotonic_now();
    if (!first) {
      const nanoseconds p = start - last_start;
      periods_->add(p);
      period_error_->add(p > period ? p - period : period - p);
      if (p > 2 * period) ++stats.overruns;
    }
    first = false;
    last_start = start;

    loop_.step(clock_.now());

    const nanoseconds end = monotonic_now();
    durations_->add(end - start);
    ++stats.cycles;
    ++cycles_this_second;
    if (end - second_start >= std::chrono::seconds(1)) {
      stats.rate_hz = static_cast<double>(cycles_this_second) / std::chrono::duration<double>(end - second_start).count();
      second_start = end;
      cycles_this_second = 0;
    }
    if (end >= next_publish) {
      stats.period_p50_us = in_us(periods_->percentile(0.50));
      stats.period_p99_us = in_us(periods_->percentile(0.99));
      stats.period_max_us = in_us(periods_->max());
      stats.duration_p50_us = in_us(durations_->percentile(0.50));
      stats.duration_p99_us = in_us(durations_->percentile(0.99));
      stats.duration_max_us = in_us(durations_->max());
      if (stats.rate_hz == 0.0) {
        stats.rate_hz = static_cast<double>(cycles_this_second) /
                        std::max(1e-9, std::chrono::duration<double>(end - second_start).count());
      }
      channels_.loop.publish(stats);
      next_publish = end + publish_period;
    }
    deadline += period;
    // After a stall, start afresh rather than run a burst of catch-up cycles.
    if (deadline < end - period) deadline = end;
    sleep_until(deadline);
  }
  stats.running = false;
  channels_.loop.publish(stats);
}

}  // namespace leadtime::haptics
