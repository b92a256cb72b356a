#pragma once

// Fixed-size timing statistics for a periodic loop: a histogram of 1 µs bins
// (percentiles without storing samples or allocating), its maximum, and a
// count per second for the rate.

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>

namespace leadtime::haptics {

class MicrosecondHistogram {
 public:
  static constexpr std::size_t bin_limit = 5000;  // 1 µs bins up to 5 ms; longer ones share the last bin

  void add(double us) noexcept {
    const double clamped = std::clamp(us, 0.0, static_cast<double>(bin_limit - 1));
    ++bins_[static_cast<std::size_t>(clamped)];
    ++count_;
    max_us_ = std::max(max_us_, us);
  }

  // The q-quantile (0..1) to the bin, nearest rank; 0 when empty.
  [[nodiscard]] double quantile(double q) const noexcept {
    if (count_ == 0) return 0.0;
    const auto rank = static_cast<std::uint64_t>(std::max(1.0, q * static_cast<double>(count_) + 0.999999));
    std::uint64_t seen = 0;
    for (std::size_t i = 0; i < bin_limit; ++i) {
      seen += bins_[i];
      if (seen >= rank) return i == bin_limit - 1 ? max_us_ : static_cast<double>(i) + 0.5;
    }
    return max_us_;
  }

  [[nodiscard]] std::uint64_t count() const noexcept { return count_; }
  [[nodiscard]] double max_us() const noexcept { return max_us_; }

 private:
  std::array<std::uint32_t, bin_limit> bins_{};
  std::uint64_t count_ = 0;
  double max_us_ = 0.0;
};

}  // namespace leadtime::haptics
