#pragma once

// The bridge's one real clock: CLOCK_MONOTONIC, the clock the device loop
// sleeps on (clock_nanosleep) and the network thread stamps arrivals with,
// so frame ages are differences on one clock that never jumps.

#include <time.h>

#include <chrono>

#include "shared/core/clock.hpp"

namespace leadtime::bridge {

[[nodiscard]] inline std::chrono::nanoseconds monotonic_now() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return std::chrono::seconds(ts.tv_sec) + std::chrono::nanoseconds(ts.tv_nsec);
}

class MonotonicClock final : public Clock {
 public:
  [[nodiscard]] std::chrono::nanoseconds now() const noexcept override { return monotonic_now(); }
};

}  // namespace leadtime::bridge
