#pragma once

// Percentiles of a stream of durations (loop periods, cycle times, round
// trips, commit times) in fixed bins: adding one never allocates, and a copy
// is a plain array. Bin i holds the durations above edge(i − 1) up to
// edge(i) (bin 0 everything up to edge(0)); the last bin also holds
// everything longer. A percentile reads as the upper edge of its bin — at
// most one bin high, never above the exact maximum, which is kept aside —
// and, in the last bin, as the maximum.
//
// The bins are a type: LinearBins (equal widths, from a first edge) or
// GeometricBins (a fixed number per octave, from a first edge).

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>

namespace leadtime {

template <std::int64_t FirstEdgeNs, std::int64_t WidthNs, std::size_t Count>
struct LinearBins {
  static_assert(WidthNs > 0 && Count > 1);
  static constexpr std::size_t count = Count;
  [[nodiscard]] static constexpr std::chrono::nanoseconds upper_edge(std::size_t bin) noexcept {
    return std::chrono::nanoseconds{FirstEdgeNs + static_cast<std::int64_t>(bin) * WidthNs};
  }
  [[nodiscard]] static constexpr std::size_t bin_of(std::chrono::nanoseconds d) noexcept {
    if (d.count() <= FirstEdgeNs) return 0;
    return static_cast<std::size_t>((d.count() - FirstEdgeNs + WidthNs - 1) / WidthNs);
  }
};

template <std::int64_t FirstEdgeNs, int PerOctave, std::size_t Count>
struct GeometricBins {
  static_assert(FirstEdgeNs > 0 && PerOctave > 0 && Count > 1);
  static constexpr std::size_t count = Count;
  static constexpr int per_octave = PerOctave;
  [[nodiscard]] static std::chrono::nanoseconds upper_edge(std::size_t bin) noexcept {
    const double edge_ns =
        static_cast<double>(FirstEdgeNs) * std::exp2(static_cast<double>(bin) / static_cast<double>(PerOctave));
    return std::chrono::nanoseconds(static_cast<std::int64_t>(std::ceil(edge_ns)));
  }
  [[nodiscard]] static std::size_t bin_of(std::chrono::nanoseconds d) noexcept {
    if (d.count() <= FirstEdgeNs) return 0;
    const double octaves = std::log2(static_cast<double>(d.count()) / static_cast<double>(FirstEdgeNs));
    auto bin = static_cast<std::size_t>(std::ceil(octaves * PerOctave - 1e-9));
    // Rounding may put a duration one bin low: its bin's edge must hold it.
    while (bin + 1 < Count && upper_edge(bin) < d) ++bin;
    return bin;
  }
};

struct HistogramSummary {
  std::uint64_t count = 0;
  std::chrono::nanoseconds p50{0};
  std::chrono::nanoseconds p99{0};
  std::chrono::nanoseconds max{0};
};

template <typename Bins>
class Histogram {
 public:
  using bins_type = Bins;
  static constexpr std::size_t bin_count = Bins::count;

  [[nodiscard]] static std::chrono::nanoseconds upper_edge(std::size_t bin) noexcept { return Bins::upper_edge(bin); }

  void add(std::chrono::nanoseconds d) noexcept {
    d = std::max(d, std::chrono::nanoseconds{0});
    ++count_;
    total_ += d;
    max_ = std::max(max_, d);
    ++bins_[std::min(Bins::bin_of(d), bin_count - 1)];
  }

  void merge(const Histogram& other) noexcept {
    count_ += other.count_;
    total_ += other.total_;
    max_ = std::max(max_, other.max_);
    for (std::size_t i = 0; i < bin_count; ++i) bins_[i] += other.bins_[i];
  }

  void clear() noexcept {
    bins_.fill(0);
    count_ = 0;
    total_ = max_ = std::chrono::nanoseconds{0};
  }

  // The smallest bin edge with at least fraction `q` (0..1] of the samples at
  // or below it (nearest rank), capped at the maximum; 0 when empty.
  [[nodiscard]] std::chrono::nanoseconds percentile(double q) const noexcept {
    if (count_ == 0) return std::chrono::nanoseconds{0};
    q = std::clamp(q, 0.0, 1.0);
    const auto needed =
        std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(count_))));
    std::uint64_t seen = 0;
    for (std::size_t i = 0; i + 1 < bin_count; ++i) {
      seen += bins_[i];
      if (seen >= needed) return std::min(max_, upper_edge(i));
    }
    return max_;  // in the last bin, which holds everything longer: only the maximum is known
  }

  [[nodiscard]] HistogramSummary summary() const noexcept { return {count_, percentile(0.5), percentile(0.99), max_}; }
  [[nodiscard]] std::uint64_t count() const noexcept { return count_; }
  [[nodiscard]] std::chrono::nanoseconds total() const noexcept { return total_; }
  [[nodiscard]] std::chrono::nanoseconds max() const noexcept { return max_; }
  [[nodiscard]] const std::array<std::uint32_t, bin_count>& bins() const noexcept { return bins_; }

 private:
  std::array<std::uint32_t, bin_count> bins_{};
  std::uint64_t count_ = 0;
  std::chrono::nanoseconds total_{0};
  std::chrono::nanoseconds max_{0};
};

// Microseconds, as the statistics report them.
[[nodiscard]] inline double in_us(std::chrono::nanoseconds d) noexcept {
  return std::chrono::duration<double, std::micro>(d).count();
}

}  // namespace leadtime
