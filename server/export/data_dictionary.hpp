#pragma once

// The data dictionary of every exported file (docs/data_dictionary.csv,
// built into the server): each column's type, unit, clock and meaning. The
// rows of the recorded tables come from their descriptors
// (server/storage/stream_catalog.hpp); the file holds them too, for its
// readers, and a unit test keeps it equal to what they give.

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "server/storage/stream_catalog.hpp"

namespace leadtime::server::exports {

struct DictionaryEntry {
  std::string file;  // the table or file name without extension, e.g. haptic_samples
  std::string column;
  std::string type;   // INTEGER, REAL, TEXT
  std::string unit;   // e.g. m, N, ns since the Unix epoch; empty for none
  std::string clock;  // server, agent or console for times; empty otherwise
  std::string meaning;

  friend bool operator==(const DictionaryEntry&, const DictionaryEntry&) = default;
};

// The header line's names, in order.
inline constexpr std::string_view dictionary_header = "file,column,type,unit,clock,meaning";

// The built-in CSV's rows with the descriptors' rows for the recorded
// tables; parsed once.
[[nodiscard]] const std::vector<DictionaryEntry>& data_dictionary();
[[nodiscard]] const DictionaryEntry* find_dictionary_entry(std::string_view file, std::string_view column);

// `entries` with the rows of `tables` in place of theirs: where the first
// of them was (at the end if none was), one row per column in order.
[[nodiscard]] std::vector<DictionaryEntry> with_table_rows(const std::vector<DictionaryEntry>& entries,
                                                           std::span<const storage::TableSpec> tables);
// The dictionary as docs/data_dictionary.csv writes it: the header, then a
// line per entry with its meaning always quoted.
[[nodiscard]] std::string dictionary_csv(const std::vector<DictionaryEntry>& entries);
// The rows of a dictionary CSV's text (the header line left out); throws
// leadtime::Error naming a line that does not have six fields.
[[nodiscard]] std::vector<DictionaryEntry> parse_dictionary(std::string_view csv_text);

// Splits one CSV text into rows of fields (RFC 4180 quoting).
[[nodiscard]] std::vector<std::vector<std::string>> parse_csv(std::string_view text);

}  // namespace leadtime::server::exports
