#pragma once

// The data dictionary of every exported file (docs/data_dictionary.csv,
// built into the server): each column's type, unit, clock and meaning.

#include <string>
#include <string_view>
#include <vector>

namespace leadtime::server::exports {

struct DictionaryEntry {
  std::string file;  // the table or file name without extension, e.g. haptic_samples
  std::string column;
  std::string type;   // INTEGER, REAL, TEXT
  std::string unit;   // e.g. m, N, ns since the Unix epoch; empty for none
  std::string clock;  // server, agent or console for times; empty otherwise
  std::string meaning;
};

// The header line's names, in order.
inline constexpr std::string_view dictionary_header = "file,column,type,unit,clock,meaning";

// Parsed once from the built-in CSV.
[[nodiscard]] const std::vector<DictionaryEntry>& data_dictionary();
[[nodiscard]] const DictionaryEntry* find_dictionary_entry(std::string_view file, std::string_view column);

// Splits one CSV text into rows of fields (RFC 4180 quoting).
[[nodiscard]] std::vector<std::vector<std::string>> parse_csv(std::string_view text);

}  // namespace leadtime::server::exports
