#include "shared/core/clock.hpp"

namespace leadtime {

std::chrono::nanoseconds SystemClock::now() const noexcept {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
      std::chrono::system_clock::now().time_since_epoch());
}

VirtualClock::VirtualClock(std::chrono::nanoseconds start) noexcept : now_ns_(start.count()) {}

std::chrono::nanoseconds VirtualClock::now() const noexcept {
  return std::chrono::nanoseconds{now_ns_.load(std::memory_order_acquire)};
}

void VirtualClock::advance(std::chrono::nanoseconds step) noexcept {
  now_ns_.fetch_add(step.count(), std::memory_order_acq_rel);
}

void VirtualClock::set(std::chrono::nanoseconds t) noexcept {
  now_ns_.store(t.count(), std::memory_order_release);
}

}  // namespace leadtime
