#include "shared/concurrency/latest_value.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <thread>

namespace leadtime::concurrency {
namespace {

struct Sample {
  std::uint64_t sequence = 0;
  std::array<std::uint64_t, 12> payload{};  // every word equals the sequence: a torn read would not
};

TEST(LatestValue, TheReaderGetsTheNewestValueOnce) {
  LatestValue<int> box;
  int out = 0;
  EXPECT_FALSE(box.take(out));
  box.publish(1);
  box.publish(2);
  box.publish(3);
  ASSERT_TRUE(box.take(out));
  EXPECT_EQ(out, 3) << "older values are overwritten, not queued";
  EXPECT_FALSE(box.take(out));
  EXPECT_EQ(box.latest(), 3);
  box.publish(4);
  EXPECT_EQ(box.latest(), 4);
}

TEST(LatestValue, TwoThreadsNeverSeeATornOrOlderValue) {
  LatestValue<Sample> box;
  constexpr std::uint64_t count = 1'000'000;
  std::thread writer([&] {
    Sample s;
    for (std::uint64_t i = 1; i <= count; ++i) {
      s.sequence = i;
      s.payload.fill(i);
      box.publish(s);
    }
  });
  std::uint64_t newest = 0;
  std::uint64_t torn = 0;
  std::uint64_t backwards = 0;
  std::uint64_t reads = 0;
  Sample s;
  while (newest < count) {
    if (!box.take(s)) continue;
    ++reads;
    for (const auto word : s.payload) torn += word != s.sequence ? 1 : 0;
    if (s.sequence <= newest) ++backwards;
    newest = s.sequence;
  }
  writer.join();
  EXPECT_EQ(torn, 0u);
  EXPECT_EQ(backwards, 0u);
  EXPECT_EQ(newest, count);
  EXPECT_GT(reads, 1u);
}

}  // namespace
}  // namespace leadtime::concurrency
