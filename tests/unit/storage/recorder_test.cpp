#include "server/storage/recorder.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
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

}  // namespace
}  // namespace leadtime::storage
