#pragma once

// What is not derived from the recorded tables' descriptors
// (server/storage/stream_catalog.hpp), checked against them: the schema the
// migrations make, and the queries of the code that reads the tables, run on
// a database made from the descriptors alone.

#include <algorithm>
#include <iterator>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "server/storage/database.hpp"
#include "server/storage/stream_catalog.hpp"

namespace leadtime::test {

// Every way the tables of `db` differ from `tables` in their columns' names,
// declared types and order (pragma_table_info), a line each; empty when
// they agree.
inline std::vector<std::string> schema_differences(storage::Database& db, std::span<const storage::TableSpec> tables) {
  std::vector<std::string> out;
  for (const storage::TableSpec& t : tables) {
    const std::string table(t.name);
    storage::Statement info(db, "SELECT name, type FROM pragma_table_info(?) ORDER BY cid");
    info.bind(1, t.name);
    std::vector<std::string> schema;
    while (info.step()) schema.push_back(info.column_text(0) + " " + info.column_text(1));
    if (schema.empty()) {
      out.push_back("table '" + table + "' is not in the schema");
      continue;
    }
    for (std::size_t i = 0; i < std::max(schema.size(), t.columns.size()); ++i) {
      const std::string described = i < t.columns.size() ? std::string(t.columns[i].name) + " " +
                                                               std::string(storage::sql_type_name(t.columns[i].type))
                                                         : "nothing";
      const std::string there = i < schema.size() ? schema[i] : "nothing";
      if (described != there) {
        out.push_back("table '" + table + "' column " + std::to_string(i + 1) + ": the schema has " + there +
                      ", the descriptor " + described);
      }
    }
  }
  return out;
}

// Makes each table of `tables` in `db` with exactly its descriptor's
// columns, replacing a table of the same name; a table the recorder upserts
// has its first column as its key.
inline void create_tables(storage::Database& db, std::span<const storage::TableSpec> tables) {
  for (const storage::TableSpec& t : tables) {
    std::string sql = "DROP TABLE IF EXISTS " + std::string(t.name) + "; CREATE TABLE " + std::string(t.name) + " (";
    for (std::size_t i = 0; i < t.columns.size(); ++i) {
      if (i > 0) sql += ", ";
      sql += std::string(t.columns[i].name) + " " + std::string(storage::sql_type_name(t.columns[i].type));
      if (i == 0 && t.write == storage::Write::update_first) sql += " PRIMARY KEY";
    }
    db.exec(sql + ");", "creating table '" + std::string(t.name) + "' from its descriptor");
  }
}

// A copy of a catalog whose table `name` has other columns (a deliberately
// wrong descriptor, for a check to catch).
class ChangedCatalog {
 public:
  ChangedCatalog(std::span<const storage::TableSpec> tables, std::string_view name,
                 std::vector<storage::ColumnSpec> columns)
      : columns_(std::move(columns)), tables_(tables.begin(), tables.end()) {
    for (storage::TableSpec& t : tables_) {
      if (t.name == name) t.columns = columns_;
    }
  }
  ChangedCatalog(const ChangedCatalog&) = delete;  // its tables point into its columns
  ChangedCatalog& operator=(const ChangedCatalog&) = delete;
  [[nodiscard]] std::span<const storage::TableSpec> tables() const noexcept { return tables_; }

 private:
  std::vector<storage::ColumnSpec> columns_;
  std::vector<storage::TableSpec> tables_;
};

// The columns of `table` without the one named `name`.
inline std::vector<storage::ColumnSpec> columns_without(const storage::TableSpec& table, std::string_view name) {
  std::vector<storage::ColumnSpec> out;
  std::copy_if(table.columns.begin(), table.columns.end(), std::back_inserter(out),
               [&](const storage::ColumnSpec& c) { return c.name != name; });
  return out;
}

}  // namespace leadtime::test
