#include "server/storage/recorder.hpp"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace leadtime::storage
