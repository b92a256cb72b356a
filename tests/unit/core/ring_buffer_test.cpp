#include "shared/core/ring_buffer.hpp"

#include <gtest/gtest.h>

#include <array>
#include <deque>
#include <random>

namespace leadtime {
namespace {

TEST(RingBuffer, KeepsTheNewestInOrderAndForgetsTheOldestOnceFull) {
  RingBuffer<int, 4> r;
  EXPECT_TRUE(r.empty());
  for (int i = 1; i <= 3; ++i) r.push(i);
  EXPECT_EQ(r.size(), 3u);
  EXPECT_EQ(r.oldest(), 1);
  EXPECT_EQ(r.newest(), 3);
  for (int i = 4; i <= 6; ++i) r.push(i);
  EXPECT_TRUE(r.full());
  EXPECT_EQ(r.size(), 4u);
  EXPECT_EQ(r[0], 3);
  EXPECT_EQ(r[3], 6);
  std::array<int, 4> copy{};
  EXPECT_EQ(r.copy_to(copy.begin()), 4u);
  EXPECT_EQ(copy, (std::array<int, 4>{3, 4, 5, 6}));
  r.clear();
  EXPECT_TRUE(r.empty());
  r.push(7);
  EXPECT_EQ(r.oldest(), 7);
  EXPECT_EQ(r.newest(), 7);
}

// Against a deque cut to the capacity, over seeded random pushes and clears.
TEST(RingBuffer, AgreesWithADequeOverRandomUse) {
  std::mt19937 rng(3);
  RingBuffer<int, 7> r;
  std::deque<int> reference;
  for (int step = 0; step < 10'000; ++step) {
    if (rng() % 97 == 0) {
      r.clear();
      reference.clear();
    } else {
      const int v = static_cast<int>(rng() % 1000);
      r.push(v);
      reference.push_back(v);
      if (reference.size() > 7) reference.pop_front();
    }
    ASSERT_EQ(r.size(), reference.size());
    for (std::size_t i = 0; i < reference.size(); ++i) ASSERT_EQ(r[i], reference[i]) << step;
  }
}

}  // namespace
}  // namespace leadtime
