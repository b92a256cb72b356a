#include "shared/concurrency/spsc_ring.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <thread>

namespace leadtime::concurrency {
namespace {

TEST(SpscRing, FirstInFirstOutUpToItsCapacity) {
  SpscRing<int, 4> ring;
  int out = 0;
  EXPECT_FALSE(ring.try_pop(out));
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(ring.try_push(i));
  EXPECT_FALSE(ring.try_push(99)) << "a full ring refuses, it does not overwrite";
  EXPECT_EQ(ring.size(), 4u);
  for (int i = 0; i < 4; ++i) {
    ASSERT_TRUE(ring.try_pop(out));
    EXPECT_EQ(out, i);
  }
  EXPECT_FALSE(ring.try_pop(out));
  // Indices wrap around the slots many times.
  for (int i = 0; i < 1000; ++i) {
    ASSERT_TRUE(ring.try_push(i));
    ASSERT_TRUE(ring.try_pop(out));
    ASSERT_EQ(out, i);
  }
}

TEST(SpscRing, TwoThreadsPassTwoMillionItemsInOrderWithoutLossOrDuplicates) {
  struct Item {
    std::uint64_t sequence = 0;
    std::uint64_t check = 0;  // must match the sequence: a torn item would not
  };
  SpscRing<Item, 1024> ring;
  constexpr std::uint64_t count = 2'000'000;
  std::uint64_t full = 0;
  std::thread producer([&] {
    for (std::uint64_t i = 1; i <= count; ++i) {
      while (!ring.try_push(Item{i, ~i})) ++full;
    }
  });
  std::uint64_t expected = 1;
  std::uint64_t bad = 0;
  Item item;
  while (expected <= count) {
    if (!ring.try_pop(item)) continue;
    if (item.sequence != expected || item.check != ~expected) ++bad;
    ++expected;
  }
  producer.join();
  EXPECT_EQ(bad, 0u);
  EXPECT_EQ(expected, count + 1);
  EXPECT_EQ(ring.size(), 0u);
  RecordProperty("producer_found_full", std::to_string(full));
}

}  // namespace
}  // namespace leadtime::concurrency
