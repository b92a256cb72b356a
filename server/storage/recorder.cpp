#include "server/storage/recorder.hpp"

#include <algorithm>
#include <cstddef>
#include <spdlog/spdlog.h>
#include <utility>

#include "server/storage/database.hpp"
#include "server/storage/record_writer.hpp"
#include "shared/core/error.hpp"

namespace leadtime::storage {

// The connections and the statements, prepared once and reused for every batch.
struct Recorder::Writer {
  explicit Writer(const std::string& path)
      : db(path),
        checkpoint_db(path),
        records(db),
        synchronous_full(db, "PRAGMA synchronous=FULL"),
        synchronous_normal(db, "PRAGMA synchronous=NORMAL") {
    db.exec(connection_pragmas, "database '" + path + "': setting the recorder's pragmas");
  }

  Database db;
  Database checkpoint_db;  // the checkpoint thread's
  RecordWriter records;
  Statement synchronous_full;
  Statement synchronous_normal;
};

namespace {

const std::string& checked_file_path(const std::string& path) {
  if (path.empty() || path == ":memory:") {
    throw Error("database '" + path + "' must be a file: the recorder writes over its own connection");
  }
  return path;
}

}  // namespace

Recorder::Recorder(const std::string& db_path, std::chrono::milliseconds flush_interval)
    // Opened and prepared here so a bad database fails the caller, not the thread.
    : writer_(std::make_unique<Writer>(checked_file_path(db_path))), flush_interval_(flush_interval) {
  thread_ = std::thread([this] { run(); });
  checkpointer_ = std::thread([this] { checkpoint_loop(); });
}

Recorder::~Recorder() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  checkpoint_wake_.notify_all();
  thread_.join();
  checkpointer_.join();
}

// PASSIVE: copies what no reader still needs, never waits for the writer,
// and syncs the WAL before and the database after (synchronous=NORMAL).
void Recorder::checkpoint_loop() {
  std::unique_lock lock(mutex_);
  for (;;) {
    checkpoint_wake_.wait_for(lock, checkpoint_interval, [&] { return stopping_; });
    if (stopping_) return;
    lock.unlock();
    const int rc = sqlite3_wal_checkpoint_v2(writer_->checkpoint_db.handle(), nullptr, SQLITE_CHECKPOINT_PASSIVE,
                                             nullptr, nullptr);
    lock.lock();
    if (rc == SQLITE_OK) ++stats_.checkpoints;  // busy (a durable flush's checkpoint): next time
  }
}

bool Recorder::record(Record r) {
  std::lock_guard lock(mutex_);
  if (queue_.size() + backlog_ >= queue_limit) {
    ++stats_.dropped;
    return false;
  }
  queue_.push_back(std::move(r));
  return true;
}

void Recorder::request_flush() {
  {
    std::lock_guard lock(mutex_);
    flush_requested_ = true;
  }
  wake_.notify_all();
}

std::uint64_t Recorder::request_durable_flush() {
  std::uint64_t ticket = 0;
  {
    std::lock_guard lock(mutex_);
    ticket = ++durable_requested_;
    flush_requested_ = true;
  }
  wake_.notify_all();
  return ticket;
}

std::uint64_t Recorder::durable_through() const {
  std::lock_guard lock(mutex_);
  return durable_done_;
}

void Recorder::flush() {
  std::unique_lock lock(mutex_);
  // The next cycle to start takes every record queued so far.
  const std::uint64_t target = cycles_started_ + 1;
  flush_requested_ = true;
  wake_.notify_all();
  flushed_.wait(lock, [&] { return cycles_done_ >= target; });
}

RecorderStats Recorder::stats() const {
  std::lock_guard lock(mutex_);
  RecorderStats s = stats_;
  s.pending = queue_.size() + backlog_;
  return s;
}

// One write cycle takes the whole queue and commits it in transactions of at
// most transaction_limit records, so that a backlog never makes one commit
// long; a durable request makes the last of them durable.
void Recorder::run() {
  Writer& w = *writer_;
  std::vector<Record> batch;
  for (;;) {
    bool stop = false;
    std::uint64_t cycle = 0;
    std::uint64_t durable_ticket = 0;  // 0: ordinary commits only
    {
      std::unique_lock lock(mutex_);
      wake_.wait_for(lock, flush_interval_, [&] { return stopping_ || flush_requested_; });
      stop = stopping_;
      flush_requested_ = false;
      cycle = ++cycles_started_;
      if (durable_requested_ > durable_done_) durable_ticket = durable_requested_;
      // Records of a failed batch stay in `batch` and go first next time;
      // otherwise the buffers trade places, so neither side reallocates.
      if (batch.empty()) {
        batch.swap(queue_);
      } else {
        for (auto& r : queue_) batch.push_back(std::move(r));
        queue_.clear();
      }
      backlog_ = batch.size();
    }
    std::string error;
    std::size_t committed = 0;  // records of `batch` on disk
    std::uint64_t transactions = 0;
    CommitTimes times;          // this cycle's, merged under the lock
    bool synced = false;
    try {
      while (committed < batch.size() || (durable_ticket != 0 && !synced)) {
        const std::size_t end = std::min(batch.size(), committed + transaction_limit);
        const bool last = end == batch.size();
        // The safety level cannot change inside a transaction: set it around.
        if (last && durable_ticket != 0) w.synchronous_full.run();
        const auto began = std::chrono::steady_clock::now();
        if (end > committed) {
          Transaction tx(w.db);
          for (std::size_t i = committed; i < end; ++i) w.records.write(batch[i]);
          tx.commit();
          times.add(std::chrono::steady_clock::now() - began);
          ++transactions;
        } else {
          // Nothing to commit: a checkpoint syncs the WAL others wrote. Busy
          // means the checkpoint thread runs one: wait for it and run ours.
          int rc = SQLITE_BUSY;
          for (int attempt = 0; attempt < 1000 && rc == SQLITE_BUSY; ++attempt) {
            rc = sqlite3_wal_checkpoint_v2(w.db.handle(), nullptr, SQLITE_CHECKPOINT_PASSIVE, nullptr, nullptr);
            if (rc == SQLITE_BUSY) std::this_thread::sleep_for(std::chrono::milliseconds(1));
          }
          if (rc != SQLITE_OK) {
            throw Error(std::string("checkpoint for a durable flush: ") + sqlite3_errmsg(w.db.handle()));
          }
        }
        committed = end;
        if (last && durable_ticket != 0) {
          w.synchronous_normal.run();
          synced = true;
        }
      }
    } catch (const Error& e) {
      error = e.what();
      w.records.reset();
      try {
        w.synchronous_normal.run();
      } catch (const Error&) {
        // Left at FULL: slower, never less safe.
      }
    }
    // What failed goes first next cycle; what was committed goes.
    batch.erase(batch.begin(), batch.begin() + static_cast<std::ptrdiff_t>(committed));
    {
      std::lock_guard lock(mutex_);
      cycles_done_ = cycle;
      stats_.written += committed;
      stats_.commits += transactions;
      stats_.commit_times.merge(times);
      backlog_ = batch.size();
      if (error.empty()) {
        // A cycle that wrote or synced something shows the database takes writes again.
        if (transactions > 0 || durable_ticket != 0) stats_.failing = 0;
        if (durable_ticket != 0) {
          ++stats_.durable_commits;
          durable_done_ = durable_ticket;
        }
      } else {
        ++stats_.failed_commits;
        ++stats_.failing;
        stats_.last_error = error;
        stats_.last_error_at = std::chrono::system_clock::now();
        spdlog::warn("recorder: commit of {} records failed, will retry: {}", batch.size(), error);
        if (stop) {
          backlog_ = 0;
          stats_.dropped += batch.size();
          spdlog::error("recorder: {} records could not be written at shutdown", batch.size());
          batch.clear();
        }
      }
    }
    flushed_.notify_all();
    if (stop) return;
  }
}

}  // namespace leadtime::storage
