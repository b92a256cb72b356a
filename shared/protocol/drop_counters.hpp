#pragma once

#include <array>
#include <atomic>
#include <cstdint>

#include "shared/protocol/wire.hpp"

namespace leadtime::wire {

// Datagrams refused, one counter per reason; written by the receiving thread,
// read by any other (statistics, API).
class DropCounters {
 public:
  void count(DecodeError e) noexcept {
    counts_[static_cast<std::size_t>(e)].fetch_add(1, std::memory_order_relaxed);
  }
  [[nodiscard]] std::uint64_t get(DecodeError e) const noexcept {
    return counts_[static_cast<std::size_t>(e)].load(std::memory_order_relaxed);
  }
  [[nodiscard]] std::uint64_t total() const noexcept {
    std::uint64_t sum = 0;
    for (std::size_t i = 1; i < decode_error_count; ++i) sum += counts_[i].load(std::memory_order_relaxed);
    return sum;
  }
  // Calls f(name, count) for every refusal reason.
  template <typename F>
  void for_each(F&& f) const {
    for (std::size_t i = 1; i < decode_error_count; ++i) {
      f(to_string(static_cast<DecodeError>(i)), counts_[i].load(std::memory_order_relaxed));
    }
  }

 private:
  std::array<std::atomic<std::uint64_t>, decode_error_count> counts_{};
};

}  // namespace leadtime::wire
