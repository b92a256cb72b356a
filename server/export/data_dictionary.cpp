#include "server/export/data_dictionary.hpp"

#include <algorithm>

#include "server/export/data_dictionary_csv.hpp"
#include "server/export/row_format.hpp"
#include "shared/core/error.hpp"

namespace leadtime::server::exports {

std::vector<std::vector<std::string>> parse_csv(std::string_view text) {
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> row;
  std::string field;
  bool quoted = false;
  bool any = false;  // the current row has begun
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') {
        field.push_back('"');
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        field.push_back(c);
      }
      continue;
    }
    if (c == '"') {
      quoted = true;
      any = true;
    } else if (c == ',') {
      row.push_back(std::move(field));
      field.clear();
      any = true;
    } else if (c == '\n') {
      row.push_back(std::move(field));
      field.clear();
      rows.push_back(std::move(row));
      row.clear();
      any = false;
    } else if (c != '\r') {
      field.push_back(c);
      any = true;
    }
  }
  if (any) {
    row.push_back(std::move(field));
    rows.push_back(std::move(row));
  }
  return rows;
}

std::vector<DictionaryEntry> parse_dictionary(std::string_view csv_text) {
  const auto rows = parse_csv(csv_text);
  std::vector<DictionaryEntry> out;
  for (std::size_t i = 1; i < rows.size(); ++i) {
    const auto& r = rows[i];
    if (r.size() != 6) {
      throw Error("docs/data_dictionary.csv: line " + std::to_string(i + 1) + " has " + std::to_string(r.size()) +
                  " fields, not 6");
    }
    out.push_back(DictionaryEntry{r[0], r[1], r[2], r[3], r[4], r[5]});
  }
  return out;
}

std::vector<DictionaryEntry> with_table_rows(const std::vector<DictionaryEntry>& entries,
                                             std::span<const storage::TableSpec> tables) {
  const auto described = [&](const DictionaryEntry& e) {
    return std::any_of(tables.begin(), tables.end(), [&](const storage::TableSpec& t) { return t.name == e.file; });
  };
  std::vector<DictionaryEntry> out;
  bool placed = false;
  const auto place = [&] {
    for (const storage::TableSpec& t : tables) {
      for (const storage::ColumnSpec& c : t.columns) {
        out.push_back(DictionaryEntry{std::string(t.name), std::string(c.name),
                                      std::string(storage::sql_type_name(c.type)), std::string(c.unit),
                                      std::string(storage::clock_name(c.clock)), std::string(c.meaning)});
      }
    }
    placed = true;
  };
  for (const DictionaryEntry& e : entries) {
    if (!described(e)) {
      out.push_back(e);
    } else if (!placed) {
      place();
    }
  }
  if (!placed) place();
  return out;
}

std::string dictionary_csv(const std::vector<DictionaryEntry>& entries) {
  std::string out(dictionary_header);
  out.push_back('\n');
  for (const DictionaryEntry& e : entries) {
    for (const std::string* field : {&e.file, &e.column, &e.type, &e.unit, &e.clock}) {
      append_csv_field(out, *field);
      out.push_back(',');
    }
    out.push_back('"');
    for (const char c : e.meaning) {
      if (c == '"') out.push_back('"');
      out.push_back(c);
    }
    out += "\"\n";
  }
  return out;
}

const std::vector<DictionaryEntry>& data_dictionary() {
  static const std::vector<DictionaryEntry> entries =
      with_table_rows(parse_dictionary(data_dictionary_csv), storage::recorded_tables());
  return entries;
}

const DictionaryEntry* find_dictionary_entry(std::string_view file, std::string_view column) {
  for (const auto& e : data_dictionary()) {
    if (e.file == file && e.column == column) return &e;
  }
  return nullptr;
}

}  // namespace leadtime::server::exports
