#pragma once

// A latest-value mailbox from one writer thread to one reader thread: the
// reader always gets the newest complete value, never a torn one, and neither
// side ever waits (a triple buffer). Older values are simply overwritten —
// right for state the other side samples at its own rate.

#include <array>
#include <atomic>
#include <cstdint>
#include <type_traits>

#include "shared/concurrency/spsc_ring.hpp"

namespace leadtime::concurrency {

template <typename T>
class LatestValue {
  static_assert(std::is_nothrow_copy_assignable_v<T> && std::is_nothrow_default_constructible_v<T>);

 public:
  // Writer only.
  void publish(const T& value) noexcept {
    slots_[back_].value = value;
    // Hand the written slot over as the new middle, marked fresh; take the old middle to write next.
    const std::uint8_t previous = middle_.exchange(static_cast<std::uint8_t>(back_ | fresh), std::memory_order_acq_rel);
    back_ = previous & index_mask;
  }

  // Reader only. True (and `out` set) when a value newer than the last one read was published.
  [[nodiscard]] bool take(T& out) noexcept {
    if ((middle_.load(std::memory_order_relaxed) & fresh) == 0) return false;
    const std::uint8_t previous = middle_.exchange(front_, std::memory_order_acq_rel);
    front_ = previous & index_mask;
    out = slots_[front_].value;
    return true;
  }

  // Reader only: the newest value published, or the last one taken if none is newer.
  [[nodiscard]] const T& latest() noexcept {
    if ((middle_.load(std::memory_order_relaxed) & fresh) != 0) {
      const std::uint8_t previous = middle_.exchange(front_, std::memory_order_acq_rel);
      front_ = previous & index_mask;
    }
    return slots_[front_].value;
  }

 private:
  static constexpr std::uint8_t index_mask = 0x3;
  static constexpr std::uint8_t fresh = 0x4;

  struct alignas(cache_line) Slot {
    T value{};
  };
  std::array<Slot, 3> slots_{};
  alignas(cache_line) std::atomic<std::uint8_t> middle_{1};
  alignas(cache_line) std::uint8_t back_ = 0;   // writer's slot
  alignas(cache_line) std::uint8_t front_ = 2;  // reader's slot
};

}  // namespace leadtime::concurrency
