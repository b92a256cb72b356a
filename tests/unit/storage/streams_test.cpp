#include "server/storage/streams.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "server/storage/database.hpp"
#include "server/storage/migrations.hpp"

namespace leadtime::storage {
namespace {

using nlohmann::json;

TEST(SampleStreams, AreListedAlongTheDataPathWithTheirTimeColumns) {
  std::vector<std::string> listed;
  for (const Stream& s : recorded_streams()) listed.push_back(std::string(s.name) + " " + std::string(s.time_column));
  EXPECT_EQ(listed, (std::vector<std::string>{
                        "haptic_samples at_ns", "operator_inputs received_at_ns", "commands issued_at_ns",
                        "odometry received_at_ns", "localizations received_at_ns", "ground_truth measured_at_ns",
                        "time_exchanges request_sent_ns", "arm_commands issued_at_ns", "arm_targets received_at_ns",
                        "arm_states received_at_ns", "ball_estimates received_at_ns", "events at_ns"}));
  ASSERT_NE(find_stream("arm_targets"), nullptr);
  EXPECT_EQ(find_stream("arm_targets")->what, "the operator's arm targets as received (can base and rim)");
  EXPECT_EQ(find_stream("sessions"), nullptr);  // a table of sessions, not a stream
  EXPECT_EQ(find_stream("nope"), nullptr);
}

TEST(SampleStreams, APageHoldsTheDescribedColumnsWithOrWithoutRows) {
  Database db(":memory:");
  (void)apply_migrations(db, LEADTIME_MIGRATIONS_DIR);
  db.exec(
      "INSERT INTO sessions(id, name, kind, agent, status, virtual_delay_ms) VALUES (1, 's', 'driving', 'a', "
      "'active', 100);"
      "INSERT INTO events(session_id, at_ns, kind, detail) VALUES (1, 30, 'b', ''), (1, 10, 'a', 'x'), "
      "(1, 20, 'c', '');");
  SampleQuery q;
  q.session_id = 1;
  const json empty = read_samples(db, *find_stream("localizations"), q);
  EXPECT_EQ(empty["columns"], json::parse(R"(["session_id","seq","measured_at_ns","received_at_ns","x_m","y_m",
                                           "heading_rad"])"));
  EXPECT_EQ(empty["rows"], json::array());
  q.limit = 2;
  const json first = read_samples(db, *find_stream("events"), q);
  EXPECT_EQ(first["columns"], json::parse(R"(["session_id","at_ns","kind","detail"])"));
  EXPECT_EQ(first["rows"], json::parse(R"([[1,10,"a","x"],[1,20,"c",""]])"));
  EXPECT_EQ(first["time_column"], "at_ns");
  EXPECT_EQ(first["next"], "20.3");  // the third row inserted
}

}  // namespace
}  // namespace leadtime::storage
