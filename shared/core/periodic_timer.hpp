#pragma once

#include <boost/asio/io_context.hpp>
#include <boost/asio/steady_timer.hpp>
#include <chrono>
#include <functional>
#include <memory>

namespace leadtime {

// Calls a function at a fixed rate on an io_context. Keeps the rate on average
// (the schedule does not drift with handler time) but does not try to catch up
// after a long stall: a suspended process resumes at the normal rate.
class PeriodicTimer {
 public:
  PeriodicTimer(boost::asio::io_context& ioc, double rate_hz)
      : timer_(ioc),
        period_(std::chrono::duration_cast<std::chrono::steady_clock::duration>(
            std::chrono::duration<double>(1.0 / rate_hz))) {}

  ~PeriodicTimer() { cancel(); }
  PeriodicTimer(const PeriodicTimer&) = delete;
  PeriodicTimer& operator=(const PeriodicTimer&) = delete;

  // The first call comes one period from now.
  void start(std::function<void()> on_tick) {
    active_ = std::make_shared<bool>(true);
    on_tick_ = std::move(on_tick);
    next_ = std::chrono::steady_clock::now();
    schedule();
  }

  void cancel() {
    if (active_) *active_ = false;
    on_tick_ = nullptr;
    timer_.cancel();
  }

 private:
  static constexpr int max_periods_behind = 4;

  void schedule() {
    const auto now = std::chrono::steady_clock::now();
    next_ += period_;
    if (next_ + max_periods_behind * period_ < now) next_ = now + period_;
    timer_.expires_at(next_);
    // A completion already queued when the timer was cancelled or destroyed
    // still runs: it checks the shared flag before touching this object.
    timer_.async_wait([this, active = active_](const boost::system::error_code& ec) {
      if (ec || !*active) return;
      on_tick_();
      if (*active) schedule();
    });
  }

  boost::asio::steady_timer timer_;
  std::chrono::steady_clock::duration period_;
  std::chrono::steady_clock::time_point next_;
  std::function<void()> on_tick_;
  std::shared_ptr<bool> active_;
};

}  // namespace leadtime
