#include "server/storage/named_row.hpp"

#include "shared/core/error.hpp"

namespace leadtime::storage {

int NamedRow::index(std::string_view column) const {
  for (int i = 0; i < s_.column_count(); ++i) {
    if (s_.column_name(i) == column) return i;
  }
  std::string names;
  for (int i = 0; i < s_.column_count(); ++i) names += (names.empty() ? "" : ", ") + std::string(s_.column_name(i));
  throw Error("no column '" + std::string(column) + "' in this result (its columns: " + names + ")");
}

std::int64_t NamedRow::integer(std::string_view column) const {
  return s_.column_int(index(column));
}
double NamedRow::real(std::string_view column) const {
  return s_.column_double(index(column));
}
std::string NamedRow::text(std::string_view column) const {
  return s_.column_text(index(column));
}
bool NamedRow::is_null(std::string_view column) const {
  return s_.column_is_null(index(column));
}

std::optional<std::int64_t> NamedRow::optional_integer(std::string_view column) const {
  const int i = index(column);
  return s_.column_is_null(i) ? std::nullopt : std::optional(s_.column_int(i));
}

std::optional<double> NamedRow::optional_real(std::string_view column) const {
  const int i = index(column);
  return s_.column_is_null(i) ? std::nullopt : std::optional(s_.column_double(i));
}

std::optional<std::string> NamedRow::optional_text(std::string_view column) const {
  const int i = index(column);
  return s_.column_is_null(i) ? std::nullopt : std::optional(s_.column_text(i));
}

}  // namespace leadtime::storage
