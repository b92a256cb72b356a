#include "shared/protocol/replay_window.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <map>
#include <optional>
#include <random>
#include <set>
#include <vector>

namespace leadtime::wire {
namespace {

constexpr std::uint64_t w = ReplayWindow::window_size;

// The slow, obvious model: remember every number accepted, and the newest.
class ReferenceWindow {
 public:
  ReplayVerdict check_and_accept(std::uint64_t s) {
    if (newest_ && s < *newest_ && *newest_ - s >= w) return ReplayVerdict::too_old;
    if (!accepted_.insert(s).second) return ReplayVerdict::replayed;
    newest_ = std::max(newest_.value_or(s), s);
    return ReplayVerdict::fresh;
  }

 private:
  std::set<std::uint64_t> accepted_;
  std::optional<std::uint64_t> newest_;
};

TEST(ReplayWindow, FirstNumberIsFreshAndItsRepeatIsReplayed) {
  ReplayWindow window;
  EXPECT_EQ(window.check_and_accept(42), ReplayVerdict::fresh);
  EXPECT_EQ(window.check_and_accept(42), ReplayVerdict::replayed);
}

TEST(ReplayWindow, ReorderedNumbersInsideTheWindowAreFreshOnce) {
  ReplayWindow window;
  for (const std::uint64_t s : {5, 3, 4, 1, 2}) EXPECT_EQ(window.check_and_accept(s), ReplayVerdict::fresh) << s;
  for (const std::uint64_t s : {1, 2, 3, 4, 5}) EXPECT_EQ(window.check_and_accept(s), ReplayVerdict::replayed) << s;
  // A gap left open can still be filled, once.
  EXPECT_EQ(window.check_and_accept(9), ReplayVerdict::fresh);
  EXPECT_EQ(window.check_and_accept(7), ReplayVerdict::fresh);
  EXPECT_EQ(window.check_and_accept(7), ReplayVerdict::replayed);
}

TEST(ReplayWindow, TheWindowSpansExactlyWindowSizeNumbers) {
  ReplayWindow window;
  ASSERT_EQ(window.check_and_accept(5000), ReplayVerdict::fresh);
  EXPECT_EQ(window.check_and_accept(5000 - (w - 1)), ReplayVerdict::fresh);
  EXPECT_EQ(window.check_and_accept(5000 - w), ReplayVerdict::too_old);
  EXPECT_EQ(window.check_and_accept(0), ReplayVerdict::too_old);
}

TEST(ReplayWindow, SlidingForgetsWhatFallsOutAndAdmitsTheSkippedNumbers) {
  ReplayWindow window;
  for (std::uint64_t s = 1; s <= 2 * w; s += 2) ASSERT_EQ(window.check_and_accept(s), ReplayVerdict::fresh);
  // Slide by less than a window: the old bit of each skipped slot must not stick.
  const std::uint64_t top = 2 * w + w / 2;
  ASSERT_EQ(window.check_and_accept(top), ReplayVerdict::fresh);
  for (std::uint64_t s = 2 * w + 1; s < top; ++s) EXPECT_EQ(window.check_and_accept(s), ReplayVerdict::fresh) << s;
  EXPECT_EQ(window.check_and_accept(top - w + 1), ReplayVerdict::replayed);  // odd, accepted before the slide
  EXPECT_EQ(window.check_and_accept(top - w), ReplayVerdict::too_old);
}

TEST(ReplayWindow, AJumpOfMoreThanAWindowStartsItAfresh) {
  ReplayWindow window;
  for (std::uint64_t s = 1; s <= 10; ++s) ASSERT_EQ(window.check_and_accept(s), ReplayVerdict::fresh);
  ASSERT_EQ(window.check_and_accept(10 + 3 * w + 5), ReplayVerdict::fresh);
  // Same slots as 1..10 modulo the window size, but different numbers.
  for (std::uint64_t s = 1 + 3 * w; s <= 10 + 3 * w; ++s) {
    EXPECT_EQ(window.check_and_accept(s), ReplayVerdict::fresh) << s;
  }
  EXPECT_EQ(window.check_and_accept(10), ReplayVerdict::too_old);
}

TEST(ReplayWindow, ResetForgetsTheSession) {
  ReplayWindow window;
  ASSERT_EQ(window.check_and_accept(100'000), ReplayVerdict::fresh);
  ASSERT_EQ(window.check_and_accept(1), ReplayVerdict::too_old);
  window.reset();
  EXPECT_EQ(window.check_and_accept(1), ReplayVerdict::fresh);
  EXPECT_EQ(window.check_and_accept(100'000), ReplayVerdict::fresh);
}

TEST(ReplayWindow, WorksAtBothEndsOfTheSixtyFourBitRange) {
  constexpr std::uint64_t top = std::numeric_limits<std::uint64_t>::max();
  ReplayWindow window;
  EXPECT_EQ(window.check_and_accept(0), ReplayVerdict::fresh);
  EXPECT_EQ(window.check_and_accept(0), ReplayVerdict::replayed);
  EXPECT_EQ(window.check_and_accept(top), ReplayVerdict::fresh);
  EXPECT_EQ(window.check_and_accept(top - (w - 1)), ReplayVerdict::fresh);
  EXPECT_EQ(window.check_and_accept(top - w), ReplayVerdict::too_old);
  EXPECT_EQ(window.check_and_accept(0), ReplayVerdict::too_old);
  EXPECT_EQ(window.check_and_accept(top), ReplayVerdict::replayed);
}

// 10,000 numbers sent in order, delayed so that each arrives up to a window
// late, with a fifth of them repeated later; several seeds.
TEST(ReplayWindow, SeededReorderingSweepAcceptsEachAtMostOnceAndLosesNoneInsideTheWindow) {
  for (const std::uint32_t seed : {1U, 2U, 3U, 20261212U}) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> delay(0.0, static_cast<double>(w));
    std::vector<std::pair<double, std::uint64_t>> arrivals;  // (arrival time, sequence)
    for (std::uint64_t s = 1; s <= 10'000; ++s) {
      arrivals.emplace_back(static_cast<double>(s) + delay(rng), s);
      if (rng() % 5 == 0) arrivals.emplace_back(static_cast<double>(s) + 3.0 * delay(rng), s);
    }
    std::sort(arrivals.begin(), arrivals.end());

    ReplayWindow window;
    ReferenceWindow reference;
    std::map<std::uint64_t, int> accepted;
    std::uint64_t newest = 0;
    std::size_t lost = 0;
    for (const auto& [at, s] : arrivals) {
      const bool inside = newest < s || newest - s < w;
      const ReplayVerdict v = window.check_and_accept(s);
      ASSERT_EQ(v, reference.check_and_accept(s)) << "seed " << seed << ", sequence " << s;
      if (v == ReplayVerdict::fresh) ++accepted[s];
      if (inside && accepted[s] == 0) ++lost;
      newest = std::max(newest, s);
    }
    EXPECT_EQ(lost, 0u) << "seed " << seed;
    EXPECT_TRUE(std::all_of(accepted.begin(), accepted.end(), [](const auto& a) { return a.second <= 1; }));
    // Delays under a window never push a first copy out of it, so nothing is missing.
    EXPECT_EQ(accepted.size(), 10'000u) << "seed " << seed;
  }
}

}  // namespace
}  // namespace leadtime::wire
