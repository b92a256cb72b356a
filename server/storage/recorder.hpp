#pragma once

// Writes every recorded sample to SQLite on its own thread, in batched
// transactions, so no network or stream thread ever waits on the disk.

#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <thread>
#include <variant>
#include <vector>

#include "server/storage/commit_times.hpp"

namespace leadtime::storage {

struct CommandRecord {
  std::int64_t session_id = 0;
  std::uint64_t sequence = 0;
  std::chrono::nanoseconds issued_at{0};
  std::chrono::nanoseconds exec_at{0};
  double speed_mps = 0.0;
  double curvature_per_m = 0.0;
  bool spin = false;             // a turn on the spot at turn_rate_radps
  double turn_rate_radps = 0.0;
};

struct OdometryRecord {
  std::int64_t session_id = 0;
  std::uint64_t sequence = 0;
  std::chrono::nanoseconds measured_at{0};
  std::chrono::nanoseconds received_at{0};
  double x_m = 0.0;
  double y_m = 0.0;
  double heading_rad = 0.0;
  double speed_mps = 0.0;
  double turn_rate_radps = 0.0;
  std::uint64_t last_command_sequence = 0;
};

struct InputRecord {
  std::int64_t session_id = 0;
  std::int64_t client_sequence = 0;
  std::chrono::nanoseconds received_at{0};
  double client_time_ms = 0.0;
  double speed_mps = 0.0;
  double curvature_per_m = 0.0;
  std::string source;
};

struct EventRecord {
  std::int64_t session_id = 0;
  std::chrono::nanoseconds at{0};
  std::string kind;
  std::string detail;
};

// A laser fix, or (kind ground_truth) the simulated robot's true pose.
struct PoseRecord {
  enum class Kind : std::uint8_t { localization, ground_truth };
  Kind kind = Kind::localization;
  std::int64_t session_id = 0;
  std::uint64_t sequence = 0;
  std::chrono::nanoseconds measured_at{0};
  std::chrono::nanoseconds received_at{0};
  double x_m = 0.0;
  double y_m = 0.0;
  double heading_rad = 0.0;
  std::uint32_t collisions = 0;  // ground truth: contacts so far
};

// One haptic cycle while a device was connected (server clock).
struct HapticSampleRecord {
  using Vec = std::array<double, 3>;
  std::int64_t session_id = 0;
  std::chrono::nanoseconds at{0};
  std::uint64_t device_sequence = 0;
  Vec device_position_m{};
  Vec device_velocity_mps{};
  std::uint32_t buttons = 0;
  bool engaged = false;
  bool rotate_mode = false;
  Vec handle_position_m{};
  Vec environment_force_n{};
  Vec coupling_force_n{};
  double obstacle_fx_n = 0.0;
  double obstacle_fy_n = 0.0;
  std::uint32_t collision_points = 0;
  bool spin = false;
  double speed_mps = 0.0;
  double curvature_per_m = 0.0;
  double turn_rate_radps = 0.0;
};

struct TimeExchangeRecord {
  std::int64_t session_id = 0;
  std::chrono::nanoseconds request_sent{0};
  std::chrono::nanoseconds request_received{0};
  std::chrono::nanoseconds reply_sent{0};
  std::chrono::nanoseconds reply_received{0};
};

// Catching: an arm command sent (issued: server clock, exec: agent clock).
struct ArmCommandRecord {
  std::int64_t session_id = 0;
  std::uint64_t sequence = 0;
  std::chrono::nanoseconds issued_at{0};
  std::chrono::nanoseconds exec_at{0};
  std::string_view mode;  // operator_target, automatic, home (a literal)
  std::array<double, 3> target_m{};
};

// Catching: one operator target as received (before the intent stage and
// the walls), and the can's rim there with the can as at home.
struct ArmTargetRecord {
  std::int64_t session_id = 0;
  std::int64_t client_sequence = 0;
  std::chrono::nanoseconds received_at{0};
  double client_time_ms = 0.0;
  std::array<double, 3> base_m{};
  std::array<double, 3> rim_m{};
  std::string source;
};

// Catching: the arm as the agent measured it.
struct ArmStateRecord {
  std::int64_t session_id = 0;
  std::chrono::nanoseconds measured_at{0};  // agent clock
  std::chrono::nanoseconds received_at{0};
  std::array<double, 6> q_rad{};
  std::array<double, 6> qd_radps{};
  std::uint64_t last_command_sequence = 0;
  bool assisted = false;
  std::uint32_t throws_fired = 0;
  std::uint32_t last_throw_number = 0;
  std::string_view last_verdict = "none";  // none, caught, missed (a literal)
  double last_closest_m = 0.0;
};

// Catching: one ball EKF estimate as the agent sent it.
struct BallEstimateRecord {
  std::int64_t session_id = 0;
  std::chrono::nanoseconds estimate_at{0};  // agent clock
  std::chrono::nanoseconds received_at{0};
  std::uint32_t throw_number = 0;
  bool valid = false;
  bool in_flight = false;
  std::array<double, 3> position_m{};
  std::array<double, 3> velocity_mps{};
  std::array<double, 21> covariance{};  // upper triangle, row by row
};

// A session's provenance as it stands after a change (migration 0007): the
// whole row, written over the one before (the change itself is an event).
struct ProvenanceRecord {
  std::int64_t session_id = 0;
  std::chrono::nanoseconds at{0};  // server clock, since the Unix epoch
  std::string server_version;
  std::string config_sha256;  // hex, of the effective configuration as canonical JSON
  double tau_v_ms = 0.0;
  std::string link_json;      // the link settings, a JSON object
  std::string input_device;   // empty: none seen yet
  std::string stereo_mode;    // empty: no console has said
};

using Record = std::variant<CommandRecord, OdometryRecord, InputRecord, EventRecord, PoseRecord, TimeExchangeRecord,
                            HapticSampleRecord, ArmCommandRecord, ArmStateRecord, BallEstimateRecord, ProvenanceRecord,
                            ArmTargetRecord>;

// The statement each haptic sample runs (bench_recorder's plain-SQLite ceiling runs it too).
extern const char* const haptic_sample_insert_sql;

struct RecorderStats {
  std::uint64_t written = 0;
  std::uint64_t pending = 0;
  std::uint64_t dropped = 0;         // refused because the queue was full
  std::uint64_t failed_commits = 0;  // retried later; nothing is thrown away
  std::uint64_t commits = 0;         // batches committed
  std::uint64_t durable_commits = 0; // of which synced to disk before the recorder went on
  std::uint64_t checkpoints = 0;     // WAL checkpoints, run beside the commits
  CommitTimes commit_times;          // BEGIN to COMMIT of each committed batch
  std::string last_error;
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
  explicit Recorder(const std::string& db_path, std::chrono::milliseconds flush_interval = std::chrono::milliseconds(100));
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
