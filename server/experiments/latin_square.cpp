#include "server/experiments/latin_square.hpp"

namespace leadtime::server::experiments {

std::size_t latin_square_rows(std::size_t conditions) noexcept {
  if (conditions == 0) return 0;
  return conditions % 2 == 0 ? conditions : 2 * conditions;
}

std::vector<std::size_t> latin_square_row(std::size_t n, std::size_t row) {
  std::vector<std::size_t> order;
  if (n == 0) return order;
  row %= latin_square_rows(n);
  const std::size_t shift = row % n;
  // The first row runs 0, 1, n−1, 2, n−2, …; the others add the row number.
  order.reserve(n);
  std::size_t low = 1, high = n - 1;
  for (std::size_t j = 0; j < n; ++j) {
    std::size_t c = 0;
    if (j == 0) {
      c = 0;
    } else if (j % 2 == 1) {
      c = low++;
    } else {
      c = high--;
    }
    order.push_back((c + shift) % n);
  }
  // Odd n: the second n rows are the first n reversed.
  if (row >= n) std::vector<std::size_t>(order.rbegin(), order.rend()).swap(order);
  return order;
}

std::size_t least_used_row(std::size_t conditions, const std::vector<int>& uses) {
  const std::size_t rows = latin_square_rows(conditions);
  std::size_t best = 0;
  for (std::size_t r = 1; r < rows; ++r) {
    const int u = r < uses.size() ? uses[r] : 0;
    const int b = best < uses.size() ? uses[best] : 0;
    if (u < b) best = r;
  }
  return best;
}

}  // namespace leadtime::server::experiments
