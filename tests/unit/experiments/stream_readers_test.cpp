// The replay's and the analyses' queries are written by hand: they must read
// only columns the recorded tables' descriptors name. Each check runs them on
// a database whose recorded tables are made from the descriptors alone.

#include <gtest/gtest.h>

#include <chrono>
#include <string>

#include "server/experiments/analysis_report.hpp"
#include "server/experiments/replay.hpp"
#include "server/storage/database.hpp"
#include "server/storage/migrations.hpp"
#include "server/storage/record_writer.hpp"
#include "server/storage/stream_catalog.hpp"
#include "shared/core/error.hpp"
#include "tests/support/stream_catalog_checks.hpp"

namespace leadtime::server::experiments {
namespace {

using namespace std::chrono_literals;

constexpr ReplayRange replayed{5, 1'000'000'000, 2'000'000'000};

// A second of session 5, written through the recorder's statements.
void record_a_second(storage::Database& db) {
  storage::RecordWriter writer(db);
  writer.write(storage::OdometryRecord{5, 1, 1'150'000'000ns, 1'200'000'000ns, 1.5, -2.5, 0.25, 0.8, 0.1, 1});
  writer.write(storage::CommandRecord{5, 1, 1'100'000'000ns, 1'300'000'000ns, 0.6, 0.0, true, 0.4});
  storage::ArmStateRecord arm;
  arm.session_id = 5;
  arm.measured_at = 1'250'000'000ns;
  arm.received_at = 1'300'000'000ns;
  arm.q_rad = {0.3, -0.2, 0.1, 0.0, 0.05, 0.0};
  arm.last_throw_number = 2;
  arm.last_verdict = "caught";
  arm.last_closest_m = 0.04;
  writer.write(arm);
  storage::BallEstimateRecord ball;
  ball.session_id = 5;
  ball.estimate_at = 1'350'000'000ns;
  ball.received_at = 1'400'000'000ns;
  ball.throw_number = 3;
  ball.valid = true;
  ball.position_m = {3.0, 0.2, 1.4};
  writer.write(ball);
}

TEST(StreamReaders, TheReplayReadsOnlyDescribedColumns) {
  storage::Database db(":memory:");
  test::create_tables(db, storage::recorded_tables());
  record_a_second(db);
  const Replay replay = Replay::load(db, replayed, models::FunnelParams{}, models::BallFilterParams{});
  EXPECT_EQ(replay.rows(), 4u);
  const auto frame = replay.frame_at(0.5, 1);
  EXPECT_EQ(frame["robot"]["x_m"], 1.5);
  EXPECT_EQ(frame["robot"]["y_m"], -2.5);
  EXPECT_EQ(frame["command"]["mode"], "spin");
  EXPECT_EQ(frame["command"]["turn_rate_radps"], 0.4);
  EXPECT_EQ(frame["catching"]["arm"]["joints_rad"][0], 0.3);
  EXPECT_EQ(frame["catching"]["last_throw"]["throw_number"], 2);
  EXPECT_EQ(frame["catching"]["last_throw"]["caught"], true);
  EXPECT_EQ(frame["catching"]["ball"]["throw_number"], 3);
  EXPECT_EQ(frame["catching"]["ball"]["position_m"][0], 3.0);
}

TEST(StreamReaders, ADescriptorWithoutAColumnTheReplayReadsFailsIt) {
  const storage::TableSpec& arm_states = *storage::find_table("arm_states");
  const test::ChangedCatalog changed(storage::recorded_tables(), "arm_states",
                                     test::columns_without(arm_states, "last_verdict"));
  storage::Database db(":memory:");
  test::create_tables(db, changed.tables());
  try {
    (void)Replay::load(db, replayed, models::FunnelParams{}, models::BallFilterParams{});
    FAIL() << "the replay read a column its descriptor does not have";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no such column: last_verdict"), std::string::npos) << e.what();
  }
}

// The study tables from the migrations, the recorded ones from `tables`.
void migrate_with(storage::Database& db, std::span<const storage::TableSpec> tables) {
  (void)storage::apply_migrations(db, LEADTIME_MIGRATIONS_DIR);
  test::create_tables(db, tables);
}

TEST(StreamReaders, TheAnalysesReadOnlyDescribedColumns) {
  storage::Database db(":memory:");
  migrate_with(db, storage::recorded_tables());
  EXPECT_TRUE(load_trials(db, 1, {}).empty());  // every statement prepared; no study, no trial
  for (const char* column : {"in_flight", "throw_number"}) {
    const test::ChangedCatalog changed(storage::recorded_tables(), "ball_estimates",
                                       test::columns_without(*storage::find_table("ball_estimates"), column));
    storage::Database wrong(":memory:");
    migrate_with(wrong, changed.tables());
    try {
      (void)load_trials(wrong, 1, {});
      ADD_FAILURE() << "the analyses read ball_estimates." << column << ", which its descriptor lacks";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("no such column: ") + column), std::string::npos) << e.what();
    }
  }
  const test::ChangedCatalog no_rim(storage::recorded_tables(), "arm_targets",
                                    test::columns_without(*storage::find_table("arm_targets"), "rim_y_m"));
  storage::Database wrong(":memory:");
  migrate_with(wrong, no_rim.tables());
  EXPECT_THROW((void)load_trials(wrong, 1, {}), Error);
}

}  // namespace
}  // namespace leadtime::server::experiments
