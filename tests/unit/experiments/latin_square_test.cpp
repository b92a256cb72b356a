#include "server/experiments/latin_square.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <utility>

namespace leadtime::server::experiments {
namespace {

TEST(LatinSquare, EveryConditionAtEveryPositionAndAfterEveryOtherEquallyOften) {
  for (std::size_t n = 1; n <= 7; ++n) {
    const std::size_t rows = latin_square_rows(n);
    EXPECT_EQ(rows, n % 2 == 0 ? n : 2 * n) << n;
    std::vector<std::vector<int>> at_position(n, std::vector<int>(n, 0));
    std::map<std::pair<std::size_t, std::size_t>, int> followed;
    for (std::size_t r = 0; r < rows; ++r) {
      const auto order = latin_square_row(n, r);
      ASSERT_EQ(order.size(), n);
      auto sorted = order;
      std::sort(sorted.begin(), sorted.end());
      for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(sorted[i], i) << "row " << r << " is a permutation";
      for (std::size_t p = 0; p < n; ++p) ++at_position[p][order[p]];
      for (std::size_t p = 0; p + 1 < n; ++p) ++followed[{order[p], order[p + 1]}];
    }
    const int per_position = static_cast<int>(rows / n);
    for (std::size_t p = 0; p < n; ++p) {
      for (std::size_t c = 0; c < n; ++c) EXPECT_EQ(at_position[p][c], per_position) << "n " << n;
    }
    // Each ordered pair of different conditions adjacent once (even n) or twice (odd n).
    if (n > 1) {
      EXPECT_EQ(followed.size(), n * (n - 1)) << "n " << n;
      for (const auto& [pair, count] : followed) EXPECT_EQ(count, per_position) << "n " << n;
    }
  }
}

TEST(LatinSquare, ThreeConditionsGiveTheSixOrders) {
  // A, B, C (Experiment 3): the square and its reverse are all six permutations.
  std::vector<std::vector<std::size_t>> orders;
  for (std::size_t r = 0; r < 6; ++r) orders.push_back(latin_square_row(3, r));
  EXPECT_EQ(orders[0], (std::vector<std::size_t>{0, 1, 2}));
  std::sort(orders.begin(), orders.end());
  EXPECT_EQ(std::unique(orders.begin(), orders.end()), orders.end());
}

TEST(LatinSquare, TheNextSubjectGetsTheLeastUsedRowSoCancellationsKeepTheBalance) {
  EXPECT_EQ(least_used_row(3, {}), 0u);
  EXPECT_EQ(least_used_row(3, {1, 1, 0, 1, 1, 1}), 2u);
  // Row 1's session was cancelled (its count went back to 0): it is given again.
  EXPECT_EQ(least_used_row(2, {1, 0}), 1u);
  EXPECT_EQ(least_used_row(2, {1}), 1u);
  EXPECT_EQ(least_used_row(2, {2, 2}), 0u);
  EXPECT_EQ(latin_square_row(4, 5), latin_square_row(4, 1));  // taken modulo the rows
}

}  // namespace
}  // namespace leadtime::server::experiments
