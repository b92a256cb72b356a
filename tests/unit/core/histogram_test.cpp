#include "shared/core/histogram.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace leadtime {
namespace {

using namespace std::chrono_literals;

// 1 µs bins up to 20 ms, as the bridge keeps its loop's durations.
using DurationHistogram = Histogram<LinearBins<0, 1000, 20'001>>;

TEST(Histogram, EmptyReadsZero) {
  DurationHistogram h;
  EXPECT_EQ(h.summary().count, 0u);
  EXPECT_EQ(h.percentile(0.5), 0ns);
  EXPECT_EQ(h.max(), 0ns);
}

TEST(Histogram, PercentilesAreBinEdgesAtMostOneMicrosecondHigh) {
  DurationHistogram h;
  for (int i = 0; i < 99; ++i) h.add(1ms);
  h.add(1003400ns);
  h.add(7ms);
  const HistogramSummary s = h.summary();
  EXPECT_EQ(s.count, 101u);
  EXPECT_EQ(s.p50, 1ms);
  EXPECT_EQ(s.p99, 1004us) << "the 100th of 101 samples is 1.0034 ms, read as its bin's edge";
  EXPECT_EQ(s.max, 7ms) << "the maximum is exact";
  EXPECT_EQ(h.percentile(1.0), 7ms);
}

TEST(Histogram, MatchesASortedReferenceOnRandomSamples) {
  std::mt19937 rng(7);
  std::lognormal_distribution<double> dist(std::log(1e6), 0.3);  // around 1 ms
  DurationHistogram h;
  std::vector<std::int64_t> samples;
  for (int i = 0; i < 5000; ++i) {
    const auto d = static_cast<std::int64_t>(dist(rng));
    samples.push_back(d);
    h.add(std::chrono::nanoseconds(d));
  }
  std::sort(samples.begin(), samples.end());
  for (const double q : {0.5, 0.9, 0.99}) {
    const auto exact = samples[static_cast<std::size_t>(std::ceil(q * samples.size())) - 1];
    const auto approx = h.percentile(q).count();
    EXPECT_GE(approx, exact) << q;
    EXPECT_LT(approx - exact, 1'000) << q;
  }
}

TEST(Histogram, ShortSamplesReadExactlyAsTheirMaximum) {
  DurationHistogram h;
  h.add(3200ns);
  h.add(2500ns);
  EXPECT_EQ(h.percentile(0.5), 3us);
  EXPECT_EQ(h.percentile(1.0), 3200ns) << "a bin edge above the maximum reads as the maximum";
}

TEST(Histogram, BeyondTwentyMillisecondsReadsAsTheMaximum) {
  DurationHistogram h;
  h.add(1ms);
  h.add(80ms);
  h.add(30ms);
  EXPECT_EQ(h.percentile(0.3), 1ms);
  EXPECT_EQ(h.percentile(0.5), 80ms) << "past the last bin only the maximum is known";
  h.clear();
  EXPECT_EQ(h.count(), 0u);
  EXPECT_EQ(h.max(), 0ns);
}

}  // namespace
}  // namespace leadtime
