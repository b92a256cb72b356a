#pragma once

// Percentiles of a stream of durations (loop periods, cycle times, round
// trips) without allocating after construction: 1 µs bins up to 20 ms, the
// exact maximum kept aside. A percentile reads as the upper edge of its bin
// (at most 1 µs high, never above the maximum); beyond 20 ms it reads as the
// maximum.

#include <chrono>
#include <cstdint>
#include <vector>

namespace leadtime::bridge {

struct DurationSummary {
  std::uint64_t count = 0;
  std::chrono::nanoseconds p50{0};
  std::chrono::nanoseconds p99{0};
  std::chrono::nanoseconds max{0};
};

class DurationHistogram {
 public:
  static constexpr std::chrono::nanoseconds bin_width{1'000};
  static constexpr std::size_t bin_count = 20'000;  // 20 ms

  DurationHistogram() : bins_(bin_count, 0) {}

  void add(std::chrono::nanoseconds d) noexcept;
  void clear() noexcept;

  // The smallest bin edge with at least fraction `q` (0..1] of the samples at or below it.
  [[nodiscard]] std::chrono::nanoseconds percentile(double q) const noexcept;
  [[nodiscard]] DurationSummary summary() const noexcept;
  [[nodiscard]] std::uint64_t count() const noexcept { return count_; }
  [[nodiscard]] std::chrono::nanoseconds max() const noexcept { return max_; }

 private:
  std::vector<std::uint32_t> bins_;  // sized once, here
  std::uint64_t overflow_ = 0;
  std::uint64_t count_ = 0;
  std::chrono::nanoseconds max_{0};
};

}  // namespace leadtime::bridge
