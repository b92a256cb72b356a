#include "server/storage/stream_catalog.hpp"

#include <gtest/gtest.h>

#include <numeric>
#include <string>
#include <vector>

#include "server/storage/database.hpp"
#include "server/storage/migrations.hpp"
#include "server/storage/record_columns.hpp"
#include "server/storage/stream_catalog_tables.hpp"
#include "shared/core/error.hpp"
#include "tests/support/stream_catalog_checks.hpp"

namespace leadtime::storage {
namespace {

std::vector<std::string> table_names(std::span<const TableSpec> tables) {
  std::vector<std::string> names;
  for (const TableSpec& t : tables) names.emplace_back(t.name);
  return names;
}

std::size_t column_count(std::span<const TableSpec> tables) {
  return std::accumulate(tables.begin(), tables.end(), std::size_t{0},
                         [](std::size_t n, const TableSpec& t) { return n + t.columns.size(); });
}

TEST(StreamCatalog, ListsTheSessionTablesThenTheStreamsInTheExportsOrder) {
  EXPECT_EQ(table_names(recorded_tables()),
            (std::vector<std::string>{"sessions", "session_provenance", "commands", "odometry", "operator_inputs",
                                      "events", "localizations", "ground_truth", "time_exchanges", "haptic_samples",
                                      "arm_commands", "arm_targets", "arm_states", "ball_estimates"}));
  EXPECT_EQ(sample_streams().size(), 12u);
  EXPECT_EQ(sample_streams().front().name, "commands");
  EXPECT_EQ(column_count(recorded_tables()), 164u);
  ASSERT_NE(find_table("arm_states"), nullptr);
  EXPECT_EQ(find_table("arm_states")->columns.size(), 21u);
  EXPECT_EQ(find_table("subjects"), nullptr);  // study data: not a recorded table
  const ColumnSpec* exec = find_column(*find_table("commands"), "exec_at_ns");
  ASSERT_NE(exec, nullptr);
  EXPECT_EQ(exec->clock, Clock::agent);
  EXPECT_EQ(exec->unit, units::epoch_ns);
  EXPECT_EQ(find_column(*find_table("commands"), "nope"), nullptr);
}

// The migrations stay the schema's history; what they add up to must be
// what the descriptors say, column for column.
TEST(StreamCatalog, TheMigratedSchemaHasEveryDescribedColumnWithItsTypeInOrder) {
  Database db(":memory:");
  (void)apply_migrations(db, LEADTIME_MIGRATIONS_DIR);
  EXPECT_EQ(test::schema_differences(db, recorded_tables()), std::vector<std::string>{});
}

TEST(StreamCatalog, AWrongDescriptorIsCaughtByTheSchemaCheck) {
  Database db(":memory:");
  (void)apply_migrations(db, LEADTIME_MIGRATIONS_DIR);
  const TableSpec& odometry = *find_table("odometry");
  std::vector<ColumnSpec> renamed(odometry.columns.begin(), odometry.columns.end());
  renamed[2].name = "measured_ns";
  const test::ChangedCatalog a(recorded_tables(), "odometry", renamed);
  EXPECT_EQ(
      test::schema_differences(db, a.tables()),
      std::vector<std::string>{
          "table 'odometry' column 3: the schema has measured_at_ns INTEGER, the descriptor measured_ns INTEGER"});

  const TableSpec& arm_states = *find_table("arm_states");
  std::vector<ColumnSpec> retyped(arm_states.columns.begin(), arm_states.columns.end());
  retyped.back().type = SqlType::text;
  const test::ChangedCatalog b(recorded_tables(), "arm_states", retyped);
  EXPECT_EQ(
      test::schema_differences(db, b.tables()),
      std::vector<std::string>{
          "table 'arm_states' column 21: the schema has last_closest_m REAL, the descriptor last_closest_m TEXT"});

  const test::ChangedCatalog c(recorded_tables(), "ball_estimates",
                               test::columns_without(*find_table("ball_estimates"), "cov_66"));
  EXPECT_EQ(
      test::schema_differences(db, c.tables()),
      std::vector<std::string>{"table 'ball_estimates' column 33: the schema has cov_66 REAL, the descriptor nothing"});

  const TableSpec& commands = *find_table("commands");
  std::vector<ColumnSpec> swapped(commands.columns.begin(), commands.columns.end());
  std::swap(swapped[4], swapped[5]);
  const test::ChangedCatalog d(recorded_tables(), "commands", swapped);
  EXPECT_EQ(test::schema_differences(db, d.tables()).size(), 2u);

  TableSpec nowhere = odometry;
  nowhere.name = "nowhere";
  EXPECT_EQ(test::schema_differences(db, std::span(&nowhere, 1)),
            std::vector<std::string>{"table 'nowhere' is not in the schema"});
}

// The helper the readers' checks build their database with makes the same schema.
TEST(StreamCatalog, TablesMadeFromTheDescriptorsAloneMatchThem) {
  Database db(":memory:");
  test::create_tables(db, recorded_tables());
  EXPECT_EQ(test::schema_differences(db, recorded_tables()), std::vector<std::string>{});
  Statement count(db, "SELECT count(*) FROM sqlite_master WHERE type = 'table'");
  ASSERT_TRUE(count.step());
  EXPECT_EQ(count.column_int(0), 14);
}

TEST(StreamCatalog, TheRecordersStatementsNameEveryColumnInOrder) {
  EXPECT_EQ(insert_sql(*find_table("odometry")),
            "INSERT INTO odometry(session_id, seq, measured_at_ns, received_at_ns, x_m, y_m, heading_rad, speed_mps, "
            "turn_rate_radps, last_command_seq) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10)");
  // A command sent again under its sequence number replaces the first.
  EXPECT_EQ(insert_sql(*find_table("arm_commands")),
            "INSERT OR REPLACE INTO arm_commands(session_id, seq, issued_at_ns, exec_at_ns, mode, target_x_m, "
            "target_y_m, target_z_m) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8)");
  EXPECT_EQ(insert_sql(*find_table("session_provenance")),
            "INSERT INTO session_provenance(session_id, server_version, config_sha256, tau_v_ms, link, input_device, "
            "stereo_mode, recorded_at) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, "
            "strftime('%Y-%m-%dT%H:%M:%fZ', ?8 / 1e9, 'unixepoch')) ON CONFLICT(session_id) DO UPDATE SET "
            "server_version = excluded.server_version, config_sha256 = excluded.config_sha256, "
            "tau_v_ms = excluded.tau_v_ms, link = excluded.link, input_device = excluded.input_device, "
            "stereo_mode = excluded.stereo_mode, recorded_at = excluded.recorded_at");
  EXPECT_TRUE(insert_sql(*find_table("haptic_samples"))
                  .ends_with("turn_rate_radps) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, "
                             "?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16, ?17, ?18, "
                             "?19, ?20, ?21, ?22, ?23, ?24, ?25, ?26, ?27, ?28)"));
  EXPECT_THROW((void)insert_sql(*find_table("sessions")), Error);  // written by the session registry
  EXPECT_EQ(column_list(*find_table("events")), "session_id, at_ns, kind, detail");
}

TEST(StreamCatalog, AStatementRefusesADescriptorNotMadeFromItsRecordsColumns) {
  Database db(":memory:");
  test::create_tables(db, recorded_tables());
  try {
    const RecordStatement<catalog::odometry_columns> wrong(db, catalog::localizations);
    FAIL() << "accepted";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "table 'localizations': its descriptor does not list the record's columns");
  }
  EXPECT_TRUE(same_columns(catalog::odometry, catalog::odometry_columns));
  EXPECT_FALSE(same_columns(catalog::localizations, catalog::odometry_columns));
}

TEST(StreamCatalog, EveryDescriptorIsSoundAndABrokenOneIsNamed) {
  for (const TableSpec& t : recorded_tables()) EXPECT_EQ(catalog::descriptor_problem(t), "") << t.name;
  const TableSpec& events = *find_table("events");
  std::vector<ColumnSpec> twice(events.columns.begin(), events.columns.end());
  twice[3].name = "kind";
  TableSpec broken = events;
  broken.columns = twice;
  EXPECT_EQ(catalog::descriptor_problem(broken), "a column is named twice");
  broken = events;
  broken.time_column = "happened_at_ns";
  EXPECT_EQ(catalog::descriptor_problem(broken), "the time column is not one of the columns");
  std::vector<ColumnSpec> untimed(events.columns.begin(), events.columns.end());
  untimed[1].clock = Clock::none;
  broken = events;
  broken.columns = untimed;
  EXPECT_EQ(catalog::descriptor_problem(broken), "a time in ns since the Unix epoch is an INTEGER on a clock");
  std::vector<ColumnSpec> console_time(events.columns.begin(), events.columns.end());
  console_time[1].clock = Clock::console;
  broken.columns = console_time;
  EXPECT_EQ(catalog::descriptor_problem(broken),
            "the time column is not a server or agent time in ns since the Unix epoch");
  std::vector<ColumnSpec> unexplained(events.columns.begin(), events.columns.end());
  unexplained[2].meaning = "";
  broken.columns = unexplained;
  EXPECT_EQ(catalog::descriptor_problem(broken), "every column needs a name and a meaning");
}

}  // namespace
}  // namespace leadtime::storage
