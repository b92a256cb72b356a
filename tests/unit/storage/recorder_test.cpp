#include "server/storage/recorder.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <thread>

#include "server/storage/database.hpp"
#include "server/storage/migrations.hpp"

namespace leadtime::storage {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;

class RecorderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = fs::temp_directory_path() / ("leadtime-rec-" + std::to_string(::getpid()) + ".db");
    fs::remove(path_);
    Database db(path_.string());
    (void)apply_migrations(db, LEADTIME_MIGRATIONS_DIR);
    db.exec("INSERT INTO sessions(id, name, kind, agent, status, virtual_delay_ms) "
            "VALUES (1, 's', 'driving', '127.0.0.1:1', 'active', 100)");
  }
  void TearDown() override {
    fs::remove(path_);
    fs::remove(path_.string() + "-wal");
    fs::remove(path_.string() + "-shm");
  }
  std::int64_t count(const std::string& table) {
    Database db(path_.string());
    Statement q(db, "SELECT COUNT(*) FROM " + table);
    return q.step() ? q.column_int(0) : -1;
  }
  fs::path path_;
};

TEST_F(RecorderTest, EveryRecordFromSeveralThreadsIsWritten) {
  Recorder recorder(path_.string(), 20ms);
  constexpr int per_thread = 2000;
  auto produce = [&](int thread) {
    for (int i = 0; i < per_thread; ++i) {
      const auto seq = static_cast<std::uint64_t>(thread * per_thread + i + 1);
      ASSERT_TRUE(recorder.record(OdometryRecord{1, seq, 1ns * i, 2ns * i, 0.1 * i, 0, 0, 0, 0, 0}));
      ASSERT_TRUE(recorder.record(CommandRecord{1, seq, 1ns * i, 3ns * i, 1.0, 0.0}));
    }
  };
  std::thread a(produce, 0), b(produce, 1);
  a.join();
  b.join();
  recorder.flush();
  EXPECT_EQ(count("odometry"), 2 * per_thread);
  EXPECT_EQ(count("commands"), 2 * per_thread);
  const auto s = recorder.stats();
  EXPECT_EQ(s.written, 4u * per_thread);
  EXPECT_EQ(s.dropped, 0u);
  EXPECT_EQ(s.failed_commits, 0u);
}

TEST_F(RecorderTest, WhatIsQueuedAtDestructionIsStillWritten) {
  {
    Recorder recorder(path_.string(), 10s);  // no timed flush before destruction
    for (int i = 0; i < 100; ++i) {
      ASSERT_TRUE(recorder.record(EventRecord{1, 1ns * i, "test", "event " + std::to_string(i)}));
    }
  }
  EXPECT_EQ(count("events"), 100);
}

TEST_F(RecorderTest, AFailingBatchIsKeptAndCountedNotLost) {
  Recorder recorder(path_.string(), 10ms);
  // Session 99 does not exist: the foreign key fails the whole batch.
  ASSERT_TRUE(recorder.record(EventRecord{99, 1ns, "orphan", ""}));
  recorder.flush();
  const auto s = recorder.stats();
  EXPECT_GE(s.failed_commits, 1u);
  EXPECT_NE(s.last_error.find("FOREIGN KEY"), std::string::npos) << s.last_error;
  EXPECT_EQ(count("events"), 0);
}

// A trigger refuses every insert while the switch row is there, as a full
// disk refuses the writes; deleting the row gives the space back.
TEST_F(RecorderTest, CommitsThatFailThenSucceedLeaveTheFailureAsHistoryAndWriteEverything) {
  {
    Database db(path_.string());
    db.exec(
        "CREATE TABLE disk_full(x); INSERT INTO disk_full VALUES (1); "
        "CREATE TRIGGER refuse_events BEFORE INSERT ON events WHEN EXISTS (SELECT 1 FROM disk_full) "
        "BEGIN SELECT RAISE(ABORT, 'database or disk is full'); END;");
  }
  Recorder recorder(path_.string(), 10s);
  const auto before = std::chrono::system_clock::now();
  for (int i = 0; i < 20; ++i) ASSERT_TRUE(recorder.record(EventRecord{1, 1ns * i, "test", ""}));
  recorder.flush();
  recorder.flush();
  const auto failing = recorder.stats();
  EXPECT_EQ(failing.failed_commits, 2u);
  EXPECT_EQ(failing.failing, 2u);
  EXPECT_EQ(failing.pending, 20u);
  EXPECT_NE(failing.last_error.find("database or disk is full"), std::string::npos) << failing.last_error;
  ASSERT_TRUE(failing.last_error_at.has_value());
  EXPECT_GE(*failing.last_error_at, before - 1s);
  EXPECT_EQ(count("events"), 0);
  {
    Database db(path_.string());
    db.exec("DELETE FROM disk_full");
  }
  recorder.flush();
  const auto healthy = recorder.stats();
  EXPECT_EQ(healthy.failing, 0u);
  EXPECT_EQ(healthy.failed_commits, 2u);  // kept as history, with the last error and its time
  EXPECT_EQ(healthy.last_error, failing.last_error);
  EXPECT_EQ(healthy.last_error_at, failing.last_error_at);
  EXPECT_EQ(healthy.pending, 0u);
  EXPECT_EQ(healthy.written, 20u);
  EXPECT_EQ(healthy.dropped, 0u);
  EXPECT_EQ(count("events"), 20);
}

TEST_F(RecorderTest, EachCommittedBatchIsTimedAndCounted) {
  Recorder recorder(path_.string(), 10s);
  for (int batch = 0; batch < 3; ++batch) {
    for (int i = 0; i < 50; ++i) ASSERT_TRUE(recorder.record(EventRecord{1, 1ns * i, "test", ""}));
    recorder.flush();
  }
  recorder.flush();  // nothing queued: no batch, nothing timed
  const auto s = recorder.stats();
  EXPECT_EQ(s.commits, 3u);
  EXPECT_EQ(s.written, 150u);
  EXPECT_EQ(s.commit_times.count(), 3u);
  std::uint64_t binned = 0;
  for (const auto n : s.commit_times.bins()) binned += n;
  EXPECT_EQ(binned, 3u);
  EXPECT_GT(s.commit_times.max().count(), 0);
  EXPECT_LE(s.commit_times.percentile(0.5), s.commit_times.max());
  EXPECT_EQ(s.commit_times.percentile(1.0), s.commit_times.max());
  EXPECT_GE(s.commit_times.total(), s.commit_times.max());
}

TEST(CommitTimesTest, PercentilesReadTheUpperEdgeOfTheirBinWithinOneBin) {
  CommitTimes t;
  // 1 ms … 100 ms in 1 ms steps: the true p50 is 50 ms, p99 99 ms.
  for (int i = 1; i <= 100; ++i) t.add(std::chrono::milliseconds(i));
  const double bin_ratio = std::exp2(1.0 / CommitTimes::bins_type::per_octave);  // ≈ 1.19
  const auto p50 = static_cast<double>(t.percentile(0.5).count());
  const auto p99 = static_cast<double>(t.percentile(0.99).count());
  EXPECT_GE(p50, 50e6);
  EXPECT_LE(p50, 50e6 * bin_ratio);
  EXPECT_GE(p99, 99e6);
  EXPECT_LE(p99, 100e6);  // capped at the maximum
  EXPECT_EQ(t.percentile(1.0), 100ms);
  EXPECT_EQ(t.count(), 100u);
  EXPECT_EQ(t.total(), 5050ms);
  // Every duration lands in a bin whose edge holds it, one bin at most above the next lower edge.
  for (std::int64_t d_ns = 1; d_ns < 20'000'000'000; d_ns = d_ns * 3 + 7) {
    CommitTimes one;
    one.add(std::chrono::nanoseconds(d_ns));
    std::size_t bin = 0;
    while (one.bins()[bin] == 0) ++bin;
    if (bin + 1 < CommitTimes::bin_count) {
      EXPECT_GE(CommitTimes::upper_edge(bin).count(), d_ns) << d_ns;
    }
    if (bin > 0) {
      EXPECT_LT(CommitTimes::upper_edge(bin - 1).count(), d_ns) << d_ns;
    }
  }
}

// The study runner's durable trial commit: the request returns at once, and
// the commit it asks for carries everything queued before it, on disk.
TEST_F(RecorderTest, ADurableFlushCommitsWhatWasQueuedWithoutTheCallerWaiting) {
  Recorder recorder(path_.string(), 10s);  // no timed flush: only the request writes
  for (int i = 0; i < 500; ++i) ASSERT_TRUE(recorder.record(EventRecord{1, 1ns * i, "sample", ""}));
  // Another writer holds the database, so the durable commit cannot happen yet.
  Database blocker(path_.string());
  blocker.exec("BEGIN IMMEDIATE");
  const std::uint64_t ticket = recorder.request_durable_flush();
  EXPECT_EQ(ticket, 1u);
  // Neither asking nor recording waits for the disk: both return while the commit is held up.
  for (int i = 0; i < 100; ++i) ASSERT_TRUE(recorder.record(EventRecord{1, 1ns * (500 + i), "later", ""}));
  EXPECT_LT(recorder.durable_through(), ticket);
  EXPECT_EQ(count("events"), 0);
  blocker.exec("COMMIT");
  for (int i = 0; i < 500 && recorder.durable_through() < ticket; ++i) std::this_thread::sleep_for(10ms);
  ASSERT_EQ(recorder.durable_through(), ticket);
  // A second connection sees every record queued before the request.
  Database reader(path_.string());
  Statement q(reader, "SELECT COUNT(*) FROM events WHERE kind = 'sample'");
  ASSERT_TRUE(q.step());
  EXPECT_EQ(q.column_int(0), 500);
  const auto s = recorder.stats();
  EXPECT_EQ(s.durable_commits, 1u);
  EXPECT_EQ(s.failed_commits, 0u);
  // The connection went back to synchronous=NORMAL for the ordinary commits after it.
  recorder.flush();
  EXPECT_EQ(count("events"), 600);
  EXPECT_EQ(recorder.stats().durable_commits, 1u);
}

TEST_F(RecorderTest, ADurableFlushWithNothingQueuedStillCompletes) {
  Recorder recorder(path_.string(), 10s);
  // Written by another connection: the recorder's checkpoint syncs it.
  Database other(path_.string());
  other.exec("INSERT INTO events(session_id, at_ns, kind) VALUES (1, 5, 'trial_row')");
  const std::uint64_t first = recorder.request_durable_flush();
  const std::uint64_t second = recorder.request_durable_flush();
  EXPECT_EQ(second, first + 1);
  for (int i = 0; i < 500 && recorder.durable_through() < second; ++i) std::this_thread::sleep_for(10ms);
  EXPECT_EQ(recorder.durable_through(), second);
  EXPECT_EQ(recorder.stats().commits, 0u);
  EXPECT_GE(recorder.stats().durable_commits, 1u);
  EXPECT_EQ(count("events"), 1);
}

TEST_F(RecorderTest, AProvenanceRecordReplacesTheSessionsRow) {
  Recorder recorder(path_.string(), 10s);
  ProvenanceRecord p{1, std::chrono::seconds(1'700'000'000), "0.1.0", std::string(64, 'a'), 100.0, "{}", "", ""};
  ASSERT_TRUE(recorder.record(p));
  p.input_device = "keyboard";
  p.stereo_mode = "anaglyph";
  p.at += 1500ms;
  ASSERT_TRUE(recorder.record(p));
  recorder.flush();
  Database reader(path_.string());
  Statement q(reader, "SELECT COUNT(*), input_device, stereo_mode, recorded_at FROM session_provenance");
  ASSERT_TRUE(q.step());
  EXPECT_EQ(q.column_int(0), 1);
  EXPECT_EQ(q.column_text(1), "keyboard");
  EXPECT_EQ(q.column_text(2), "anaglyph");
  EXPECT_EQ(q.column_text(3), "2023-11-14T22:13:21.500Z");
}

TEST_F(RecorderTest, AnArmTargetIsWrittenWithItsBaseRimAndSource) {
  Recorder recorder(path_.string(), 10s);
  ASSERT_TRUE(recorder.record(ArmTargetRecord{1, 42, std::chrono::nanoseconds(1'700'000'000'123'456'789), 812.5,
                                              {0.45, -0.1, 1.4}, {0.45, -0.1, 1.55}, "script"}));
  recorder.flush();
  Database reader(path_.string());
  Statement q(reader,
              "SELECT client_seq, received_at_ns, client_time_ms, base_x_m, base_y_m, base_z_m, rim_x_m, rim_y_m, "
              "rim_z_m, source FROM arm_targets WHERE session_id = 1");
  ASSERT_TRUE(q.step());
  EXPECT_EQ(q.column_int(0), 42);
  EXPECT_EQ(q.column_int(1), 1'700'000'000'123'456'789);
  EXPECT_DOUBLE_EQ(q.column_double(2), 812.5);
  EXPECT_DOUBLE_EQ(q.column_double(4), -0.1);
  EXPECT_DOUBLE_EQ(q.column_double(5), 1.4);
  EXPECT_DOUBLE_EQ(q.column_double(8), 1.55);
  EXPECT_EQ(q.column_text(9), "script");
  EXPECT_FALSE(q.step());
}

// Every table's rows as JSON objects keyed by column, in the order written.
nlohmann::json recorded_rows(const fs::path& path, const std::string& table) {
  Database db(path.string());
  Statement q(db, "SELECT * FROM " + table + " ORDER BY rowid");
  nlohmann::json rows = nlohmann::json::array();
  while (q.step()) {
    nlohmann::json row = nlohmann::json::object();
    for (int i = 0; i < q.column_count(); ++i) {
      const std::string name(q.column_name(i));
      switch (q.column_type(i)) {
        case SQLITE_INTEGER: row[name] = q.column_int(i); break;
        case SQLITE_FLOAT: row[name] = q.column_double(i); break;
        case SQLITE_TEXT: row[name] = q.column_text(i); break;
        default: row[name] = nullptr;
      }
    }
    rows.push_back(std::move(row));
  }
  return rows;
}

// Each member lands in its own column: every value differs, so two swapped
// bindings would show.
TEST_F(RecorderTest, EveryRecordIsWrittenMemberForMemberIntoItsColumns) {
  using nlohmann::json;
  {
    Recorder recorder(path_.string(), 10s);
    ASSERT_TRUE(recorder.record(CommandRecord{1, 7, 101ns, 102ns, 0.5, -0.25, true, 0.75}));
    ASSERT_TRUE(recorder.record(OdometryRecord{1, 8, 201ns, 202ns, 1.5, 2.5, 0.125, 0.625, -0.375, 6}));
    ASSERT_TRUE(recorder.record(InputRecord{1, 9, 301ns, 12.5, 0.875, 0.0625, "gamepad"}));
    ASSERT_TRUE(recorder.record(EventRecord{1, 401ns, "link_up", "detail text"}));
    ASSERT_TRUE(recorder.record(PoseRecord{PoseRecord::Kind::localization, 1, 10, 501ns, 502ns, 3.5, 4.5, -1.25, 0}));
    ASSERT_TRUE(recorder.record(PoseRecord{PoseRecord::Kind::ground_truth, 1, 11, 601ns, 602ns, 5.5, 6.5, 1.75, 3}));
    ASSERT_TRUE(recorder.record(TimeExchangeRecord{1, 701ns, 702ns, 703ns, 704ns}));
    HapticSampleRecord h;
    h.session_id = 1;
    h.at = 801ns;
    h.device_sequence = 12;
    h.device_position_m = {0.01, 0.02, 0.03};
    h.device_velocity_mps = {0.11, 0.12, 0.13};
    h.buttons = 5;
    h.engaged = true;
    h.rotate_mode = false;
    h.handle_position_m = {0.21, 0.22, 0.23};
    h.environment_force_n = {1.1, 1.2, 1.3};
    h.coupling_force_n = {2.1, 2.2, 2.3};
    h.obstacle_fx_n = 3.1;
    h.obstacle_fy_n = 3.2;
    h.collision_points = 13;
    h.spin = false;
    h.speed_mps = 0.41;
    h.curvature_per_m = 0.42;
    h.turn_rate_radps = 0.43;
    ASSERT_TRUE(recorder.record(h));
    ASSERT_TRUE(recorder.record(ArmCommandRecord{1, 14, 901ns, 902ns, "automatic", {0.51, 0.52, 0.53}}));
    ASSERT_TRUE(recorder.record(ArmTargetRecord{1, 15, 1001ns, 22.5, {0.61, 0.62, 0.63}, {0.71, 0.72, 0.73}, "xr"}));
    ArmStateRecord a;
    a.session_id = 1;
    a.measured_at = 1101ns;
    a.received_at = 1102ns;
    a.q_rad = {0.81, 0.82, 0.83, 0.84, 0.85, 0.86};
    a.qd_radps = {0.91, 0.92, 0.93, 0.94, 0.95, 0.96};
    a.last_command_sequence = 16;
    a.assisted = true;
    a.throws_fired = 17;
    a.last_throw_number = 18;
    a.last_verdict = "caught";
    a.last_closest_m = 0.045;
    ASSERT_TRUE(recorder.record(a));
    BallEstimateRecord b;
    b.session_id = 1;
    b.estimate_at = 1201ns;
    b.received_at = 1202ns;
    b.throw_number = 19;
    b.valid = true;
    b.in_flight = false;
    b.position_m = {4.1, 4.2, 4.3};
    b.velocity_mps = {-5.1, -5.2, -5.3};
    for (std::size_t i = 0; i < b.covariance.size(); ++i) b.covariance[i] = 1e-3 * static_cast<double>(i + 1);
    ASSERT_TRUE(recorder.record(b));
    ASSERT_TRUE(recorder.record(ProvenanceRecord{1, std::chrono::seconds(1'700'000'000), "1.2.3", std::string(64, 'b'),
                                                 150.0, "{\"agent\":\"x\"}", "", "mono"}));
  }
  EXPECT_EQ(recorded_rows(path_, "commands"),
            json::parse(R"([{"session_id":1,"seq":7,"issued_at_ns":101,"exec_at_ns":102,"speed_mps":0.5,
              "curvature_per_m":-0.25,"mode":"spin","turn_rate_radps":0.75}])"));
  EXPECT_EQ(recorded_rows(path_, "odometry"),
            json::parse(R"([{"session_id":1,"seq":8,"measured_at_ns":201,"received_at_ns":202,"x_m":1.5,"y_m":2.5,
              "heading_rad":0.125,"speed_mps":0.625,"turn_rate_radps":-0.375,"last_command_seq":6}])"));
  EXPECT_EQ(recorded_rows(path_, "operator_inputs"),
            json::parse(R"([{"session_id":1,"client_seq":9,"received_at_ns":301,"client_time_ms":12.5,
              "speed_mps":0.875,"curvature_per_m":0.0625,"source":"gamepad"}])"));
  EXPECT_EQ(recorded_rows(path_, "events"),
            json::parse(R"([{"session_id":1,"at_ns":401,"kind":"link_up","detail":"detail text"}])"));
  EXPECT_EQ(recorded_rows(path_, "localizations"),
            json::parse(R"([{"session_id":1,"seq":10,"measured_at_ns":501,"received_at_ns":502,"x_m":3.5,"y_m":4.5,
              "heading_rad":-1.25}])"));
  EXPECT_EQ(recorded_rows(path_, "ground_truth"),
            json::parse(R"([{"session_id":1,"measured_at_ns":601,"x_m":5.5,"y_m":6.5,"heading_rad":1.75,
              "collisions":3}])"));
  EXPECT_EQ(recorded_rows(path_, "time_exchanges"),
            json::parse(R"([{"session_id":1,"request_sent_ns":701,"request_received_ns":702,"reply_sent_ns":703,
              "reply_received_ns":704}])"));
  EXPECT_EQ(recorded_rows(path_, "haptic_samples"),
            json::parse(R"([{"session_id":1,"at_ns":801,"device_seq":12,"device_x_m":0.01,"device_y_m":0.02,
              "device_z_m":0.03,"device_vx_mps":0.11,"device_vy_mps":0.12,"device_vz_mps":0.13,"buttons":5,
              "engaged":1,"rotate_mode":0,"handle_x_m":0.21,"handle_y_m":0.22,"handle_z_m":0.23,
              "environment_fx_n":1.1,"environment_fy_n":1.2,"environment_fz_n":1.3,"coupling_fx_n":2.1,
              "coupling_fy_n":2.2,"coupling_fz_n":2.3,"obstacle_fx_n":3.1,"obstacle_fy_n":3.2,
              "collision_points":13,"mode":"arc","speed_mps":0.41,"curvature_per_m":0.42,
              "turn_rate_radps":0.43}])"));
  EXPECT_EQ(recorded_rows(path_, "arm_commands"),
            json::parse(R"([{"session_id":1,"seq":14,"issued_at_ns":901,"exec_at_ns":902,"mode":"automatic",
              "target_x_m":0.51,"target_y_m":0.52,"target_z_m":0.53}])"));
  EXPECT_EQ(recorded_rows(path_, "arm_targets"),
            json::parse(R"([{"session_id":1,"client_seq":15,"received_at_ns":1001,"client_time_ms":22.5,
              "base_x_m":0.61,"base_y_m":0.62,"base_z_m":0.63,"rim_x_m":0.71,"rim_y_m":0.72,"rim_z_m":0.73,
              "source":"xr"}])"));
  EXPECT_EQ(recorded_rows(path_, "arm_states"),
            json::parse(R"([{"session_id":1,"measured_at_ns":1101,"received_at_ns":1102,"q1_rad":0.81,"q2_rad":0.82,
              "q3_rad":0.83,"q4_rad":0.84,"q5_rad":0.85,"q6_rad":0.86,"qd1_radps":0.91,"qd2_radps":0.92,
              "qd3_radps":0.93,"qd4_radps":0.94,"qd5_radps":0.95,"qd6_radps":0.96,"last_command_seq":16,
              "assisted":1,"throws_fired":17,"last_throw_number":18,"last_verdict":"caught",
              "last_closest_m":0.045}])"));
  json ball = json::parse(R"({"session_id":1,"estimate_at_ns":1201,"received_at_ns":1202,"throw_number":19,"valid":1,
              "in_flight":0,"x_m":4.1,"y_m":4.2,"z_m":4.3,"vx_mps":-5.1,"vy_mps":-5.2,"vz_mps":-5.3})");
  int k = 0;
  for (int i = 1; i <= 6; ++i) {
    for (int j = i; j <= 6; ++j) ball["cov_" + std::to_string(i) + std::to_string(j)] = 1e-3 * (++k);
  }
  EXPECT_EQ(k, 21);
  EXPECT_EQ(recorded_rows(path_, "ball_estimates"), json::array({ball}));
  EXPECT_EQ(recorded_rows(path_, "session_provenance"),
            json::parse(R"([{"session_id":1,"server_version":"1.2.3","config_sha256":")" + std::string(64, 'b') +
                        R"(","tau_v_ms":150.0,"link":"{\"agent\":\"x\"}","input_device":null,"stereo_mode":"mono",
              "recorded_at":"2023-11-14T22:13:20.000Z"}])"));
}

}  // namespace
}  // namespace leadtime::storage
