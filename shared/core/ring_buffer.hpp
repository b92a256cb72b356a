#pragma once

// A fixed-capacity history: push() adds the newest and, once full, forgets the
// oldest. Indexed oldest first. Storage is inline (std::array), so pushing
// never allocates and the type is usable in the hot loops; one thread only
// (for handing data between threads, see shared/concurrency/spsc_ring.hpp).

#include <array>
#include <cstddef>

namespace leadtime {

template <typename T, std::size_t Capacity>
class RingBuffer {
  static_assert(Capacity > 0);

 public:
  static constexpr std::size_t capacity = Capacity;

  void push(const T& value) noexcept {
    slots_[next_] = value;
    next_ = (next_ + 1) % Capacity;
    if (size_ < Capacity) ++size_;
  }
  void clear() noexcept { next_ = size_ = 0; }

  [[nodiscard]] std::size_t size() const noexcept { return size_; }
  [[nodiscard]] bool empty() const noexcept { return size_ == 0; }
  [[nodiscard]] bool full() const noexcept { return size_ == Capacity; }

  // i = 0 is the oldest kept, size() − 1 the newest.
  [[nodiscard]] const T& operator[](std::size_t i) const noexcept {
    return slots_[(next_ + Capacity - size_ + i) % Capacity];
  }
  [[nodiscard]] T& operator[](std::size_t i) noexcept { return slots_[(next_ + Capacity - size_ + i) % Capacity]; }
  [[nodiscard]] const T& oldest() const noexcept { return (*this)[0]; }
  [[nodiscard]] const T& newest() const noexcept { return (*this)[size_ - 1]; }
  [[nodiscard]] T& newest() noexcept { return (*this)[size_ - 1]; }

  // Copies the kept values, oldest first, to `out` (room for size() values); returns the count.
  template <typename OutputIt>
  std::size_t copy_to(OutputIt out) const noexcept {
    for (std::size_t i = 0; i < size_; ++i) *out++ = (*this)[i];
    return size_;
  }

 private:
  std::array<T, Capacity> slots_{};
  std::size_t next_ = 0;  // where the next push goes
  std::size_t size_ = 0;
};

}  // namespace leadtime
