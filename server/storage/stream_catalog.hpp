#pragma once

// The recorded tables, one descriptor each: the table and its columns in the
// schema's order, each with type, unit, clock and meaning. The recorder's
// statements, the export's tables and columns, the samples route's streams
// and the data dictionary's rows for these tables come from here; the
// migrations and the replay's queries are tested against it
// (tests/unit/storage/stream_catalog_test.cpp). The descriptors themselves
// are in stream_catalog_tables.hpp.

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

namespace leadtime::storage {

enum class SqlType : std::uint8_t { integer, real, text };
// The clock a time is on: the server's, the agent's (the robot's site), the
// console's (performance.now); none for anything not a time.
enum class Clock : std::uint8_t { none, server, agent, console };

// "INTEGER", "REAL", "TEXT": as the schema declares them.
[[nodiscard]] constexpr std::string_view sql_type_name(SqlType t) noexcept {
  constexpr std::string_view names[] = {"INTEGER", "REAL", "TEXT"};
  return names[static_cast<std::size_t>(t)];
}

// "server", "agent", "console"; empty for none (the data dictionary's spelling).
[[nodiscard]] constexpr std::string_view clock_name(Clock c) noexcept {
  constexpr std::string_view names[] = {"", "server", "agent", "console"};
  return names[static_cast<std::size_t>(c)];
}

// Units shared by many columns, spelled as the data dictionary spells them.
namespace units {
inline constexpr std::string_view epoch_ns = "ns since the Unix epoch";
inline constexpr std::string_view iso_utc = "ISO 8601 UTC";
}  // namespace units

struct ColumnSpec {
  constexpr ColumnSpec() = default;
  constexpr ColumnSpec(std::string_view name_, SqlType type_, std::string_view unit_, Clock clock_,
                       std::string_view meaning_, std::string_view written_as_ = {})
      : name(name_), type(type_), unit(unit_), clock(clock_), meaning(meaning_), written_as(written_as_) {}

  std::string_view name;
  SqlType type = SqlType::integer;
  std::string_view unit;  // empty: none
  Clock clock = Clock::none;
  std::string_view meaning;
  // The SQL expression the recorder writes, `?` standing for the bound
  // value; empty: the bound value itself.
  std::string_view written_as;
};

// How the recorder writes a table's rows.
enum class Write : std::uint8_t {
  insert,        // INSERT
  replace,       // INSERT OR REPLACE: a row with the same key replaces the one there
  update_first,  // INSERT, or on a conflict on the first column UPDATE every other column
  none,          // not written by the recorder
};

struct TableSpec {
  std::string_view name;
  std::string_view what;  // one line, as the samples route lists it
  std::span<const ColumnSpec> columns;
  Write write = Write::insert;
  // A stream's column that a trial's time range (server clock) selects rows
  // by (ground truth has only the agent's); empty for a table of sessions.
  std::string_view time_column;
  std::string_view order_by;  // the export's row order
};

// Every recorded table in the data dictionary's order: the tables of
// sessions, then the streams.
[[nodiscard]] std::span<const TableSpec> recorded_tables() noexcept;
// The streams (every table with a time column), in the export's order.
[[nodiscard]] std::span<const TableSpec> sample_streams() noexcept;
[[nodiscard]] const TableSpec* find_table(std::string_view name) noexcept;
[[nodiscard]] const ColumnSpec* find_column(const TableSpec& table, std::string_view name) noexcept;

// "a, b, c": the table's columns in order, for a SELECT.
[[nodiscard]] std::string column_list(const TableSpec& table);
// The recorder's statement for the table as its Write says, one parameter
// per column in order (?1, ?2, ...).
[[nodiscard]] std::string insert_sql(const TableSpec& table);

}  // namespace leadtime::storage
