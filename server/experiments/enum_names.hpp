#pragma once

// The names of an enum's values, in the values' order, as a database column
// and an API field spell them: one list per enum (a specialisation of
// EnumNames), and the lookups both ways.

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

#include "shared/core/error.hpp"

namespace leadtime::server::experiments {

// Specialise with `static constexpr std::array<std::string_view, N> names`,
// one name per value, the first for the value 0.
template <typename E>
struct EnumNames;

template <typename E>
[[nodiscard]] constexpr std::string_view name_of(E value) noexcept {
  return EnumNames<E>::names[static_cast<std::size_t>(value)];
}

template <typename E>
[[nodiscard]] constexpr std::optional<E> from_name(std::string_view name) noexcept {
  for (std::size_t i = 0; i < EnumNames<E>::names.size(); ++i) {
    if (EnumNames<E>::names[i] == name) return static_cast<E>(i);
  }
  return std::nullopt;
}

// The value a database column holds; a name the enum does not have is a
// leadtime::Error naming the column (the schema's CHECKs keep them out).
template <typename E>
[[nodiscard]] E stored_value(std::string_view name, std::string_view column) {
  if (const auto value = from_name<E>(name)) return *value;
  throw Error(std::string(column) + " holds '" + std::string(name) + "', which this server does not know");
}

// Every value, in order.
template <typename E>
[[nodiscard]] constexpr std::array<E, EnumNames<E>::names.size()> all_values() noexcept {
  std::array<E, EnumNames<E>::names.size()> values{};
  for (std::size_t i = 0; i < values.size(); ++i) values[i] = static_cast<E>(i);
  return values;
}

// The names quoted and listed, as a refusal names what is allowed:
// "female", "male", "other", "undisclosed".
template <typename E>
[[nodiscard]] std::string quoted_names() {
  std::string list;
  for (const std::string_view n : EnumNames<E>::names) list += (list.empty() ? "\"" : ", \"") + std::string(n) + "\"";
  return list;
}

}  // namespace leadtime::server::experiments
