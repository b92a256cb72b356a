#include "server/export/row_format.hpp"

#include <charconv>
#include <cmath>

namespace leadtime::server::exports {

std::string_view format_name(Format f) noexcept {
  return f == Format::csv ? "csv" : "jsonl";
}
std::string_view file_extension(Format f) noexcept {
  return f == Format::csv ? ".csv" : ".jsonl";
}

void append_number(std::string& out, std::int64_t value) {
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof buf, value);
  out.append(buf, r.ptr);
}

void append_number(std::string& out, double value) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, value);
  out.append(buf, r.ptr);
}

void append_csv_field(std::string& out, std::string_view text) {
  if (text.find_first_of(",\"\r\n") == std::string_view::npos) {
    out.append(text);
    return;
  }
  out.push_back('"');
  for (const char c : text) {
    if (c == '"') out.push_back('"');
    out.push_back(c);
  }
  out.push_back('"');
}

void append_json_string(std::string& out, std::string_view text) {
  static constexpr char hex[] = "0123456789abcdef";
  out.push_back('"');
  for (const char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      out.push_back('\\');
      out.push_back(c);
    } else if (u < 0x20) {
      out.append("\\u00");
      out.push_back(hex[u >> 4]);
      out.push_back(hex[u & 0xf]);
    } else {
      out.push_back(c);
    }
  }
  out.push_back('"');
}

namespace {

void append_hex(std::string& out, std::string_view bytes) {
  static constexpr char hex[] = "0123456789abcdef";
  for (const char c : bytes) {
    const auto u = static_cast<unsigned char>(c);
    out.push_back(hex[u >> 4]);
    out.push_back(hex[u & 0xf]);
  }
}

}  // namespace

RowFormat::RowFormat(Format format, std::vector<std::string> columns) : format_(format), columns_(std::move(columns)) {
  keys_.reserve(columns_.size());
  for (std::size_t i = 0; i < columns_.size(); ++i) {
    std::string key(i == 0 ? "{" : ",");
    append_json_string(key, columns_[i]);
    key.push_back(':');
    keys_.push_back(std::move(key));
  }
}

void RowFormat::append_header(std::string& out) const {
  if (format_ != Format::csv) return;
  for (std::size_t i = 0; i < columns_.size(); ++i) {
    if (i > 0) out.push_back(',');
    append_csv_field(out, columns_[i]);
  }
  out.push_back('\n');
}

void RowFormat::append_row(std::string& out, const storage::Statement& row) const {
  const bool csv = format_ == Format::csv;
  const int n = static_cast<int>(columns_.size());
  for (int i = 0; i < n; ++i) {
    if (csv) {
      if (i > 0) out.push_back(',');
    } else {
      out.append(keys_[static_cast<std::size_t>(i)]);
    }
    switch (row.column_type(i)) {
      case SQLITE_INTEGER:
        append_number(out, row.column_int(i));
        break;
      case SQLITE_FLOAT: {
        const double v = row.column_double(i);
        // JSON has no infinity; SQLite stores no NaN.
        if (!csv && !std::isfinite(v)) {
          out.append("null");
        } else {
          append_number(out, v);
        }
        break;
      }
      case SQLITE_TEXT:
        if (csv) {
          append_csv_field(out, row.column_view(i));
        } else {
          append_json_string(out, row.column_view(i));
        }
        break;
      case SQLITE_BLOB: {
        // None in the schema; written as hexadecimal text should one appear.
        std::string text;
        append_hex(text, row.column_view(i));
        if (csv) {
          out.append(text);
        } else {
          append_json_string(out, text);
        }
        break;
      }
      default:  // NULL
        if (!csv) out.append("null");
        break;
    }
  }
  out.append(csv ? "\n" : (n == 0 ? "{}\n" : "}\n"));
}

}  // namespace leadtime::server::exports
