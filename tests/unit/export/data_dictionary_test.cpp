#include "server/export/data_dictionary.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "server/export/data_dictionary_csv.hpp"
#include "server/storage/stream_catalog.hpp"
#include "shared/core/error.hpp"
#include "tests/support/stream_catalog_checks.hpp"

namespace leadtime::server::exports {
namespace {

// The lines of `text` that differ from `expected`'s, "line N: ..." each.
std::vector<std::string> differing_lines(const std::string& text, std::string_view expected) {
  const auto lines = [](std::string_view t) {
    std::vector<std::string> out;
    std::size_t at = 0;
    while (at < t.size()) {
      const auto end = t.find('\n', at);
      out.emplace_back(t.substr(at, end == std::string_view::npos ? std::string_view::npos : end - at));
      at = end == std::string_view::npos ? t.size() : end + 1;
    }
    return out;
  };
  const auto a = lines(text);
  const auto b = lines(expected);
  std::vector<std::string> out;
  for (std::size_t i = 0; i < std::max(a.size(), b.size()); ++i) {
    const std::string x = i < a.size() ? a[i] : "(none)";
    const std::string y = i < b.size() ? b[i] : "(none)";
    if (x != y) out.push_back("line " + std::to_string(i + 1) + ": " + x);
  }
  return out;
}

std::string generated_from(std::span<const storage::TableSpec> tables) {
  return dictionary_csv(with_table_rows(parse_dictionary(data_dictionary_csv), tables));
}

// docs/data_dictionary.csv holds the recorded tables' rows for its readers:
// they must be what the descriptors give, byte for byte.
TEST(DataDictionary, TheCommittedFileIsWhatTheDescriptorsGive) {
  const std::string generated = generated_from(storage::recorded_tables());
  if (generated != data_dictionary_csv) {
    const auto path = std::filesystem::temp_directory_path() / "leadtime-data_dictionary.csv";
    std::ofstream(path) << generated;
    ADD_FAILURE()
        << "docs/data_dictionary.csv differs from the descriptors (server/storage/stream_catalog_tables.hpp); "
        << "the file they give is " << path << ": copy it over docs/data_dictionary.csv";
  }
  EXPECT_EQ(differing_lines(generated, data_dictionary_csv), std::vector<std::string>{});
  EXPECT_EQ(generated.size(), data_dictionary_csv.size());
}

TEST(DataDictionary, AChangedDescriptorChangesItsRowAlone) {
  const storage::TableSpec& odometry = *storage::find_table("odometry");
  std::vector<storage::ColumnSpec> columns(odometry.columns.begin(), odometry.columns.end());
  columns[4].meaning = "Position x, somewhere";
  columns[5].unit = "cm";
  const test::ChangedCatalog changed(storage::recorded_tables(), "odometry", columns);
  const auto lines = differing_lines(generated_from(changed.tables()), data_dictionary_csv);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0].substr(lines[0].find(": ") + 2), "odometry,x_m,REAL,m,,\"Position x, somewhere\"");
  EXPECT_EQ(lines[1].substr(lines[1].find(": ") + 2), "odometry,y_m,REAL,cm,,\"Position y in the site's frame\"");
  // A column gone from a descriptor is gone from the dictionary.
  const test::ChangedCatalog fewer(storage::recorded_tables(), "ball_estimates",
                                   test::columns_without(*storage::find_table("ball_estimates"), "cov_11"));
  const auto gone = with_table_rows(parse_dictionary(data_dictionary_csv), fewer.tables());
  EXPECT_EQ(gone.size(), data_dictionary().size() - 1);
}

TEST(DataDictionary, TheRecordedTablesRowsComeFromTheirDescriptors) {
  std::size_t described = 0;
  for (const storage::TableSpec& t : storage::recorded_tables()) {
    for (const storage::ColumnSpec& c : t.columns) {
      const DictionaryEntry* e = find_dictionary_entry(t.name, c.name);
      ASSERT_NE(e, nullptr) << t.name << "." << c.name;
      EXPECT_EQ(e->meaning, c.meaning);
      EXPECT_EQ(e->type, storage::sql_type_name(c.type));
      EXPECT_EQ(e->clock, storage::clock_name(c.clock));
      ++described;
    }
  }
  EXPECT_EQ(described, 164u);
  const DictionaryEntry* exec = find_dictionary_entry("commands", "exec_at_ns");
  ASSERT_NE(exec, nullptr);
  EXPECT_EQ(*exec, (DictionaryEntry{"commands", "exec_at_ns", "INTEGER", "ns since the Unix epoch", "agent",
                                    "When the robot is to execute it (issue time plus the virtual delay, in the "
                                    "agent's clock)"}));
  // Rows of other files stay as the file has them, in its order.
  const DictionaryEntry* age = find_dictionary_entry("subjects", "age");
  ASSERT_NE(age, nullptr);
  EXPECT_EQ(age->unit, "years");
  EXPECT_EQ(data_dictionary().front().file, "studies");
  EXPECT_EQ(data_dictionary().back().file, "analysis_alpha_errors");
}

TEST(DataDictionary, TablesNotInTheFileAreAddedAtItsEnd) {
  const std::vector<DictionaryEntry> only_one{{"studies", "id", "INTEGER", "", "", "The study's id"}};
  const auto events = storage::find_table("events");
  const auto rows = with_table_rows(only_one, std::span(events, 1));
  ASSERT_EQ(rows.size(), 5u);
  EXPECT_EQ(rows[0].file, "studies");
  EXPECT_EQ(rows[4].column, "detail");
  EXPECT_TRUE(
      dictionary_csv(rows).starts_with("file,column,type,unit,clock,meaning\nstudies,id,INTEGER,,,\"The "
                                       "study's id\"\nevents,session_id,INTEGER,,,\"The session "
                                       "(sessions.id)\"\n"));
  EXPECT_THROW((void)parse_dictionary("file,column,type,unit,clock,meaning\na,b,c\n"), Error);
}

}  // namespace
}  // namespace leadtime::server::exports
