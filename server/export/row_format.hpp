#pragma once

// One row of any query as a line of tidy CSV (RFC 4180) or of JSON lines,
// appended to a buffer: integers and reals in their shortest form that reads
// back to the same value (std::to_chars), text quoted only when it must be,
// NULL as an empty field (CSV) or null (JSON).

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "server/storage/database.hpp"

namespace leadtime::server::exports {

enum class Format : std::uint8_t { csv, jsonl };

[[nodiscard]] std::string_view format_name(Format f) noexcept;     // "csv", "jsonl"
[[nodiscard]] std::string_view file_extension(Format f) noexcept;  // ".csv", ".jsonl"

// How a query's rows are written: its column names, and for JSON lines each
// column's key already escaped ({"name": for the first, ,"name": after).
class RowFormat {
 public:
  RowFormat(Format format, std::vector<std::string> columns);
  [[nodiscard]] const std::vector<std::string>& columns() const noexcept { return columns_; }
  // The CSV header line; nothing for JSON lines.
  void append_header(std::string& out) const;
  void append_row(std::string& out, const storage::Statement& row) const;

 private:
  Format format_;
  std::vector<std::string> columns_;
  std::vector<std::string> keys_;
};

void append_csv_field(std::string& out, std::string_view text);
void append_json_string(std::string& out, std::string_view text);
void append_number(std::string& out, std::int64_t value);
void append_number(std::string& out, double value);

}  // namespace leadtime::server::exports
