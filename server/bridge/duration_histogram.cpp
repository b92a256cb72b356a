#include "server/bridge/duration_histogram.hpp"

#include <algorithm>
#include <cmath>

namespace leadtime::bridge {

void DurationHistogram::add(std::chrono::nanoseconds d) noexcept {
  if (d < std::chrono::nanoseconds{0}) d = std::chrono::nanoseconds{0};
  ++count_;
  max_ = std::max(max_, d);
  // Bin i holds ((i−1)·w, i·w]; bin 0 holds exactly 0.
  const auto bin = static_cast<std::size_t>((d.count() + bin_width.count() - 1) / bin_width.count());
  if (bin < bin_count) {
    ++bins_[bin];
  } else {
    ++overflow_;
  }
}

void DurationHistogram::clear() noexcept {
  std::fill(bins_.begin(), bins_.end(), 0U);
  overflow_ = 0;
  count_ = 0;
  max_ = std::chrono::nanoseconds{0};
}

std::chrono::nanoseconds DurationHistogram::percentile(double q) const noexcept {
  if (count_ == 0) return std::chrono::nanoseconds{0};
  q = std::clamp(q, 0.0, 1.0);
  const auto needed = std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(count_))));
  std::uint64_t seen = 0;
  for (std::size_t i = 0; i < bin_count; ++i) {
    seen += bins_[i];
    if (seen >= needed) return std::min(max_, bin_width * static_cast<std::int64_t>(i));
  }
  return max_;
}

DurationSummary DurationHistogram::summary() const noexcept {
  return {count_, percentile(0.5), percentile(0.99), max_};
}

}  // namespace leadtime::bridge
