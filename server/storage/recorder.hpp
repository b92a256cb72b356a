#pragma once

// Writes every recorded sample to SQLite on its own thread, in batched
// transactions, so no network or stream thread ever waits on the disk.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "server/storage/commit_times.hpp"
#include "server/storage/records.hpp"

namespace leadtime::storage {

struct RecorderStats {
  std::uint64_t written = 0;
  std::uint64_t pending = 0;
  std::uint64_t dropped = 0;         // refused because the queue was full
  std::uint64_t failed_commits = 0;  // retried later; nothing is thrown away
  // Write cycles failed in a row, up to now: 0 once a commit succeeds again
  // (the database is healthy), the failures kept as history below.
  std::uint64_t failing = 0;
  std::uint64_t commits = 0;          // batches committed
  std::uint64_t durable_commits = 0;  // of which synced to disk before the recorder went on
  std::uint64_t checkpoints = 0;      // WAL checkpoints, run beside the commits
  CommitTimes commit_times;           // BEGIN to COMMIT of each committed batch
  std::string last_error;
  std::optional<std::chrono::system_clock::time_point> last_error_at;
};

// Where a session puts what it records: the Recorder, or a test's own sink.
class RecordSink {
 public:
  virtual ~RecordSink() = default;
  // False when the record could not be taken (it is counted as dropped).
  virtual bool record(Record r) = 0;
};

class Recorder final : public RecordSink {
 public:
  // Records waiting to be written; past this a stuck disk would exhaust
  // memory, so further records are refused and counted.
  static constexpr std::size_t queue_limit = 500'000;
  // Records in one transaction at most: a backlog is written as several, so
  // no commit grows long (a few milliseconds at the rate plain SQLite
  // manages here; under load a preempted commit takes several times that).
  static constexpr std::size_t transaction_limit = 1024;
  // The WAL is checkpointed this often on a thread and connection of the
  // recorder's own, never inside a commit (see connection_pragmas).
  static constexpr std::chrono::milliseconds checkpoint_interval{250};

  // Opens its own connection to `db_path` (a migrated database file) and
  // prepares its statements; throws leadtime::Error if it cannot.
  explicit Recorder(const std::string& db_path,
                    std::chrono::milliseconds flush_interval = std::chrono::milliseconds(100));
  ~Recorder();  // writes what is queued, then stops
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  // Thread-safe; false when the queue is full (the record is counted as dropped).
  bool record(Record r) override;
  // Blocks until every record queued before the call is committed (or a
  // commit failed); for shutdown and tests, never on a network thread.
  void flush();
  // Asks for the queue to be written now, without waiting for it.
  void request_flush();
  // Asks for the queue to be written now in a durable commit, without
  // waiting for it: synchronous=FULL for that transaction, so the WAL is
  // synced before the recorder goes on, and with it every transaction any
  // connection to the database committed before (they share the one WAL
  // file). With nothing queued, a checkpoint does the syncing. Returns a
  // ticket: durable_through() reaches it once that commit is on disk.
  std::uint64_t request_durable_flush();
  [[nodiscard]] std::uint64_t durable_through() const;
  [[nodiscard]] RecorderStats stats() const;

  // Set on the recorder's connection besides the Database defaults (WAL,
  // synchronous=NORMAL): a page cache that holds a batch's index pages, and
  // no automatic checkpoint, which would copy pages and sync the files
  // inside whichever commit crosses the threshold.
  static constexpr const char* connection_pragmas = "PRAGMA cache_size=-32768; PRAGMA wal_autocheckpoint=0;";

 private:
  struct Writer;  // the connections and the prepared statements
  void run();
  void checkpoint_loop();

  std::unique_ptr<Writer> writer_;
  std::chrono::milliseconds flush_interval_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::condition_variable flushed_;
  std::vector<Record> queue_;
  std::size_t backlog_ = 0;  // taken by the writer, not yet committed
  // Write cycles: each takes the whole queue and commits it (or fails).
  std::uint64_t cycles_started_ = 0;
  std::uint64_t cycles_done_ = 0;
  bool flush_requested_ = false;
  std::uint64_t durable_requested_ = 0;  // tickets handed out
  std::uint64_t durable_done_ = 0;       // tickets whose commit is on disk
  RecorderStats stats_;
  bool stopping_ = false;
  std::condition_variable checkpoint_wake_;
  std::thread thread_;
  std::thread checkpointer_;
};

}  // namespace leadtime::storage
