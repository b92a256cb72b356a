#include "shared/core/result.hpp"

#include <gtest/gtest.h>

#include <cstdint>

namespace leadtime {
namespace {

enum class Why : std::uint8_t { busy, ended };

TEST(Result, CarriesTheValueWhenTakenAndTheReasonAndMessageWhenRefused) {
  const Result<Why, int> taken = 42;
  ASSERT_TRUE(taken);
  EXPECT_EQ(taken.value(), 42);
  const auto refused = Result<Why, int>::refused(Why::busy, "another bridge drives this session");
  EXPECT_FALSE(refused);
  EXPECT_EQ(refused.reason(), Why::busy);
  EXPECT_EQ(refused.message(), "another bridge drives this session");
  const Result<Why> done = Taken{};
  EXPECT_TRUE(done.taken());
}

}  // namespace
}  // namespace leadtime
