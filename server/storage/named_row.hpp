#pragma once

// A statement's current row read by column name: the names (or AS aliases)
// its SELECT gives its columns, so a reader never counts positions and a
// column added to a SELECT moves nothing. A name the result does not have is
// a leadtime::Error naming it. And the other way: an optional value bound as
// NULL when it is unset.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>

#include "server/storage/database.hpp"

namespace leadtime::storage {

class NamedRow {
 public:
  explicit NamedRow(const Statement& statement) noexcept : s_(statement) {}

  [[nodiscard]] std::int64_t integer(std::string_view column) const;
  [[nodiscard]] double real(std::string_view column) const;
  [[nodiscard]] std::string text(std::string_view column) const;
  [[nodiscard]] bool is_null(std::string_view column) const;
  // Nothing for NULL.
  [[nodiscard]] std::optional<std::int64_t> optional_integer(std::string_view column) const;
  [[nodiscard]] std::optional<double> optional_real(std::string_view column) const;
  [[nodiscard]] std::optional<std::string> optional_text(std::string_view column) const;

 private:
  [[nodiscard]] int index(std::string_view column) const;

  const Statement& s_;
};

// Binds `value`, or NULL when it is unset.
template <typename T>
Statement& bind_or_null(Statement& statement, int index, const std::optional<T>& value) {
  if (!value) return statement.bind_null(index);
  if constexpr (std::is_integral_v<T>) {
    return statement.bind(index, static_cast<std::int64_t>(*value));
  } else if constexpr (std::is_floating_point_v<T>) {
    return statement.bind(index, static_cast<double>(*value));
  } else {
    return statement.bind(index, std::string_view(*value));
  }
}

}  // namespace leadtime::storage
