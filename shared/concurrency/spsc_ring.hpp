#pragma once

// A bounded single-producer/single-consumer queue between two threads (the
// haptics, link, stream and recorder threads): no locks, no allocation after
// construction, never waits. The indices sit on their own cache lines and
// each side keeps a cached copy of the other's, so the common case touches
// no shared line (rigtorp/SPSCQueue's idea).

#include <array>
#include <atomic>
#include <cstddef>
#include <new>
#include <type_traits>

namespace leadtime::concurrency {

inline constexpr std::size_t cache_line = 64;

template <typename T, std::size_t Capacity>
class SpscRing {
  static_assert(Capacity >= 2 && (Capacity & (Capacity - 1)) == 0, "capacity must be a power of two");
  static_assert(std::is_nothrow_copy_assignable_v<T> && std::is_nothrow_default_constructible_v<T>,
                "elements are copied in and out without throwing");

 public:
  static constexpr std::size_t capacity = Capacity;

  // Producer only. False when full: the caller decides what to drop.
  [[nodiscard]] bool try_push(const T& value) noexcept {
    const std::size_t head = head_.load(std::memory_order_relaxed);
    if (head - cached_tail_ == Capacity) {
      cached_tail_ = tail_.load(std::memory_order_acquire);
      if (head - cached_tail_ == Capacity) return false;
    }
    slots_[head & (Capacity - 1)] = value;
    head_.store(head + 1, std::memory_order_release);
    return true;
  }

  // Consumer only. False when empty.
  [[nodiscard]] bool try_pop(T& out) noexcept {
    const std::size_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == cached_head_) {
      cached_head_ = head_.load(std::memory_order_acquire);
      if (tail == cached_head_) return false;
    }
    out = slots_[tail & (Capacity - 1)];
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }

  // Either side; exact only when the other side is idle.
  [[nodiscard]] std::size_t size() const noexcept {
    return head_.load(std::memory_order_acquire) - tail_.load(std::memory_order_acquire);
  }

 private:
  alignas(cache_line) std::atomic<std::size_t> head_{0};  // next slot to write
  alignas(cache_line) std::size_t cached_tail_ = 0;       // producer's view of tail_
  alignas(cache_line) std::atomic<std::size_t> tail_{0};  // next slot to read
  alignas(cache_line) std::size_t cached_head_ = 0;       // consumer's view of head_
  alignas(cache_line) std::array<T, Capacity> slots_{};
};

}  // namespace leadtime::concurrency
