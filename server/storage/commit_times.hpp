#pragma once

// How long the recorder's batch commits take, in fixed bins so that adding
// one allocates nothing and a copy is a plain array: four bins per octave
// from 16 µs (bin i holds durations up to 16 µs · 2^(i/4)), about 19 %
// wide, up to some 14 s; the exact maximum is kept aside. A percentile reads
// as the upper edge of its bin, never above the maximum.

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>

namespace leadtime::storage {

struct CommitTimes {
  static constexpr std::chrono::nanoseconds first_edge{16'000};
  static constexpr int bins_per_octave = 4;
  static constexpr std::size_t bin_count = 80;

  std::uint64_t count = 0;
  std::chrono::nanoseconds total{0};
  std::chrono::nanoseconds max{0};
  std::array<std::uint32_t, bin_count> bins{};  // the last one also holds everything longer

  [[nodiscard]] static std::chrono::nanoseconds upper_edge(std::size_t bin) noexcept {
    const double edge_ns = static_cast<double>(first_edge.count()) *
                           std::exp2(static_cast<double>(bin) / static_cast<double>(bins_per_octave));
    return std::chrono::nanoseconds(static_cast<std::int64_t>(std::ceil(edge_ns)));
  }

  void add(std::chrono::nanoseconds d) noexcept {
    d = std::max(d, std::chrono::nanoseconds{0});
    ++count;
    total += d;
    max = std::max(max, d);
    std::size_t bin = 0;
    if (d > first_edge) {
      const double octaves = std::log2(static_cast<double>(d.count()) / static_cast<double>(first_edge.count()));
      bin = static_cast<std::size_t>(std::ceil(octaves * bins_per_octave - 1e-9));
    }
    // Rounding may put a duration one bin low: its bin's edge must hold it.
    while (bin + 1 < bin_count && upper_edge(bin) < d) ++bin;
    ++bins[std::min(bin, bin_count - 1)];
  }

  void merge(const CommitTimes& other) noexcept {
    count += other.count;
    total += other.total;
    max = std::max(max, other.max);
    for (std::size_t i = 0; i < bin_count; ++i) bins[i] += other.bins[i];
  }

  // The smallest bin edge with at least fraction `q` (0..1] of the commits at or below it.
  [[nodiscard]] std::chrono::nanoseconds percentile(double q) const noexcept {
    if (count == 0) return std::chrono::nanoseconds{0};
    q = std::clamp(q, 0.0, 1.0);
    const auto needed = std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(count))));
    std::uint64_t seen = 0;
    for (std::size_t i = 0; i < bin_count; ++i) {
      seen += bins[i];
      if (seen >= needed) return std::min(max, upper_edge(i));
    }
    return max;
  }
};

}  // namespace leadtime::storage
