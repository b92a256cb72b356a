#pragma once

// The order of a study's conditions per subject (docs/protocols.md): a
// balanced Latin square (Williams design), so that every condition comes at
// every position equally often and directly after every other condition
// equally often — learning and fatigue then bias no condition. With an even
// number n of conditions n orders do it; with an odd number, 2n (each order
// and its reverse).
//
// Which order the next subject gets: the row used least so far (the
// scheduler keeps the counts in its assignment table, and a cancelled
// session gives its row back), so the study stays balanced whatever is
// cancelled.

#include <cstddef>
#include <vector>

namespace leadtime::server::experiments {

// How many orders the balanced square for `conditions` has (0 for none).
[[nodiscard]] std::size_t latin_square_rows(std::size_t conditions) noexcept;

// Row `row` (taken modulo the row count): the condition indexes in order.
[[nodiscard]] std::vector<std::size_t> latin_square_row(std::size_t conditions, std::size_t row);

// The row to assign next, given how often each row is in use (one count per
// row; a shorter vector counts the missing rows as 0): the least used, the
// lowest index among equals.
[[nodiscard]] std::size_t least_used_row(std::size_t conditions, const std::vector<int>& uses);

}  // namespace leadtime::server::experiments
