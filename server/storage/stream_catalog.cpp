#include "server/storage/stream_catalog.hpp"

#include <algorithm>

#include "server/storage/stream_catalog_tables.hpp"
#include "shared/core/error.hpp"

namespace leadtime::storage {

namespace {

constexpr bool every_descriptor_sound() {
  for (std::size_t i = 0; i < std::size(catalog::all_tables); ++i) {
    const TableSpec& t = catalog::all_tables[i];
    if (!catalog::descriptor_problem(t).empty()) return false;
    // The tables of sessions have no time column; every stream has one.
    if (t.time_column.empty() != (i < catalog::session_table_count)) return false;
    for (std::size_t j = 0; j < i; ++j) {
      if (catalog::all_tables[j].name == t.name) return false;
    }
  }
  return true;
}
static_assert(every_descriptor_sound(), "a descriptor in stream_catalog_tables.hpp: see catalog::descriptor_problem");

// The column's value in the statement: its parameter, or the expression it is written as.
std::string value_sql(const ColumnSpec& c, std::size_t index) {
  const std::string parameter = "?" + std::to_string(index + 1);
  if (c.written_as.empty()) return parameter;
  std::string out;
  for (const char ch : c.written_as) {
    if (ch == '?') {
      out += parameter;
    } else {
      out.push_back(ch);
    }
  }
  return out;
}

}  // namespace

std::span<const TableSpec> recorded_tables() noexcept {
  return catalog::all_tables;
}

std::span<const TableSpec> sample_streams() noexcept {
  return recorded_tables().subspan(catalog::session_table_count);
}

const TableSpec* find_table(std::string_view name) noexcept {
  const auto tables = recorded_tables();
  const auto it = std::find_if(tables.begin(), tables.end(), [&](const TableSpec& t) { return t.name == name; });
  return it == tables.end() ? nullptr : &*it;
}

const ColumnSpec* find_column(const TableSpec& table, std::string_view name) noexcept {
  const auto it =
      std::find_if(table.columns.begin(), table.columns.end(), [&](const ColumnSpec& c) { return c.name == name; });
  return it == table.columns.end() ? nullptr : &*it;
}

std::string column_list(const TableSpec& table) {
  std::string out;
  for (const ColumnSpec& c : table.columns) {
    if (!out.empty()) out += ", ";
    out += c.name;
  }
  return out;
}

std::string insert_sql(const TableSpec& table) {
  if (table.write == Write::none) {
    throw Error("table '" + std::string(table.name) + "' is not written by the recorder");
  }
  std::string values;
  for (std::size_t i = 0; i < table.columns.size(); ++i) {
    if (i > 0) values += ", ";
    values += value_sql(table.columns[i], i);
  }
  std::string sql = table.write == Write::replace ? "INSERT OR REPLACE INTO " : "INSERT INTO ";
  sql += std::string(table.name) + "(" + column_list(table) + ") VALUES (" + values + ")";
  if (table.write == Write::update_first) {
    sql += " ON CONFLICT(" + std::string(table.columns.front().name) + ") DO UPDATE SET ";
    for (std::size_t i = 1; i < table.columns.size(); ++i) {
      const std::string name(table.columns[i].name);
      if (i > 1) sql += ", ";
      sql += name + " = excluded." + name;
    }
  }
  return sql;
}

void throw_column_mismatch(const TableSpec& table) {
  throw Error("table '" + std::string(table.name) + "': its descriptor does not list the record's columns");
}

}  // namespace leadtime::storage
