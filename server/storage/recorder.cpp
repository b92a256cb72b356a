#include "server/storage/recorder.hpp"

#include <algorithm>
#include <cstddef>
#include <cstdio>
#include <utility>

#include "server/storage/database.hpp"
#include "server/storage/provenance_row.hpp"
#include "shared/core/error.hpp"

namespace leadtime::storage {

const char* const haptic_sample_insert_sql =
    "INSERT INTO haptic_samples(session_id, at_ns, device_seq, device_x_m, device_y_m, device_z_m, "
    "device_vx_mps, device_vy_mps, device_vz_mps, buttons, engaged, rotate_mode, handle_x_m, "
    "handle_y_m, handle_z_m, environment_fx_n, environment_fy_n, environment_fz_n, coupling_fx_n, "
    "coupling_fy_n, coupling_fz_n, obstacle_fx_n, obstacle_fy_n, collision_points, mode, speed_mps, "
    "curvature_per_m, turn_rate_radps) VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)";

// Prepared once per connection and reused for every batch.
struct Recorder::Writer {
  explicit Writer(const std::string& path)
      : db(path),
        checkpoint_db(path),
        command(db,
                "INSERT OR REPLACE INTO commands(session_id, seq, issued_at_ns, exec_at_ns, speed_mps, "
                "curvature_per_m, mode, turn_rate_radps) VALUES (?,?,?,?,?,?,?,?)"),
        odometry(db,
                 "INSERT INTO odometry(session_id, seq, measured_at_ns, received_at_ns, x_m, y_m, heading_rad, "
                 "speed_mps, turn_rate_radps, last_command_seq) VALUES (?,?,?,?,?,?,?,?,?,?)"),
        input(db,
              "INSERT INTO operator_inputs(session_id, client_seq, received_at_ns, client_time_ms, speed_mps, "
              "curvature_per_m, source) VALUES (?,?,?,?,?,?,?)"),
        event(db, "INSERT INTO events(session_id, at_ns, kind, detail) VALUES (?,?,?,?)"),
        localization(db,
                     "INSERT INTO localizations(session_id, seq, measured_at_ns, received_at_ns, x_m, y_m, heading_rad) "
                     "VALUES (?,?,?,?,?,?,?)"),
        ground_truth(db,
                     "INSERT INTO ground_truth(session_id, measured_at_ns, x_m, y_m, heading_rad, collisions) "
                     "VALUES (?,?,?,?,?,?)"),
        time_exchange(db,
                      "INSERT INTO time_exchanges(session_id, request_sent_ns, request_received_ns, reply_sent_ns, "
                      "reply_received_ns) VALUES (?,?,?,?,?)"),
        haptic_sample(db, haptic_sample_insert_sql),
        arm_command(db,
                    "INSERT OR REPLACE INTO arm_commands(session_id, seq, issued_at_ns, exec_at_ns, mode, target_x_m, "
                    "target_y_m, target_z_m) VALUES (?,?,?,?,?,?,?,?)"),
        arm_target(db,
                   "INSERT INTO arm_targets(session_id, client_seq, received_at_ns, client_time_ms, base_x_m, base_y_m, "
                   "base_z_m, rim_x_m, rim_y_m, rim_z_m, source) VALUES (?,?,?,?,?,?,?,?,?,?,?)"),
        arm_state(db,
                  "INSERT INTO arm_states(session_id, measured_at_ns, received_at_ns, q1_rad, q2_rad, q3_rad, q4_rad, "
                  "q5_rad, q6_rad, qd1_radps, qd2_radps, qd3_radps, qd4_radps, qd5_radps, qd6_radps, last_command_seq, "
                  "assisted, throws_fired, last_throw_number, last_verdict, last_closest_m) "
                  "VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)"),
        ball_estimate(db,
                      "INSERT INTO ball_estimates(session_id, estimate_at_ns, received_at_ns, throw_number, valid, "
                      "in_flight, x_m, y_m, z_m, vx_mps, vy_mps, vz_mps, cov_11, cov_12, cov_13, cov_14, cov_15, cov_16, "
                      "cov_22, cov_23, cov_24, cov_25, cov_26, cov_33, cov_34, cov_35, cov_36, cov_44, cov_45, cov_46, "
                      "cov_55, cov_56, cov_66) VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)"),
        provenance(db),
        synchronous_full(db, "PRAGMA synchronous=FULL"),
        synchronous_normal(db, "PRAGMA synchronous=NORMAL") {
    db.exec(connection_pragmas, "database '" + path + "': setting the recorder's pragmas");
  }

  void write(const CommandRecord& r) {
    command.bind(1, r.session_id).bind(2, static_cast<std::int64_t>(r.sequence)).bind(3, r.issued_at.count());
    command.bind(4, r.exec_at.count()).bind(5, r.speed_mps).bind(6, r.curvature_per_m);
    command.bind(7, std::string(r.spin ? "spin" : "arc")).bind(8, r.turn_rate_radps).run();
  }
  void write(const OdometryRecord& r) {
    odometry.bind(1, r.session_id).bind(2, static_cast<std::int64_t>(r.sequence)).bind(3, r.measured_at.count());
    odometry.bind(4, r.received_at.count()).bind(5, r.x_m).bind(6, r.y_m).bind(7, r.heading_rad);
    odometry.bind(8, r.speed_mps).bind(9, r.turn_rate_radps);
    odometry.bind(10, static_cast<std::int64_t>(r.last_command_sequence)).run();
  }
  void write(const InputRecord& r) {
    input.bind(1, r.session_id).bind(2, r.client_sequence).bind(3, r.received_at.count());
    input.bind(4, r.client_time_ms).bind(5, r.speed_mps).bind(6, r.curvature_per_m).bind(7, r.source).run();
  }
  void write(const EventRecord& r) {
    event.bind(1, r.session_id).bind(2, r.at.count()).bind(3, r.kind).bind(4, r.detail).run();
  }
  void write(const PoseRecord& r) {
    if (r.kind == PoseRecord::Kind::localization) {
      localization.bind(1, r.session_id).bind(2, static_cast<std::int64_t>(r.sequence)).bind(3, r.measured_at.count());
      localization.bind(4, r.received_at.count()).bind(5, r.x_m).bind(6, r.y_m).bind(7, r.heading_rad).run();
    } else {
      ground_truth.bind(1, r.session_id).bind(2, r.measured_at.count()).bind(3, r.x_m).bind(4, r.y_m);
      ground_truth.bind(5, r.heading_rad).bind(6, static_cast<std::int64_t>(r.collisions)).run();
    }
  }
  void write(const HapticSampleRecord& r) {
    int column = 0;
    const auto put = [&](auto value) { haptic_sample.bind(++column, value); };
    const auto put_vec = [&](const HapticSampleRecord::Vec& v) {
      for (const double x : v) put(x);
    };
    put(r.session_id);
    put(static_cast<std::int64_t>(r.at.count()));
    put(static_cast<std::int64_t>(r.device_sequence));
    put_vec(r.device_position_m);
    put_vec(r.device_velocity_mps);
    put(static_cast<std::int64_t>(r.buttons));
    put(static_cast<std::int64_t>(r.engaged));
    put(static_cast<std::int64_t>(r.rotate_mode));
    put_vec(r.handle_position_m);
    put_vec(r.environment_force_n);
    put_vec(r.coupling_force_n);
    put(r.obstacle_fx_n);
    put(r.obstacle_fy_n);
    put(static_cast<std::int64_t>(r.collision_points));
    put(std::string_view(r.spin ? "spin" : "arc"));
    put(r.speed_mps);
    put(r.curvature_per_m);
    put(r.turn_rate_radps);
    haptic_sample.run();
  }
  void write(const ArmCommandRecord& r) {
    arm_command.bind(1, r.session_id).bind(2, static_cast<std::int64_t>(r.sequence)).bind(3, r.issued_at.count());
    arm_command.bind(4, r.exec_at.count()).bind(5, r.mode);
    for (int i = 0; i < 3; ++i) arm_command.bind(6 + i, r.target_m[static_cast<std::size_t>(i)]);
    arm_command.run();
  }
  void write(const ArmTargetRecord& r) {
    arm_target.bind(1, r.session_id).bind(2, r.client_sequence).bind(3, r.received_at.count()).bind(4, r.client_time_ms);
    for (int i = 0; i < 3; ++i) {
      arm_target.bind(5 + i, r.base_m[static_cast<std::size_t>(i)]);
      arm_target.bind(8 + i, r.rim_m[static_cast<std::size_t>(i)]);
    }
    arm_target.bind(11, r.source).run();
  }
  void write(const ArmStateRecord& r) {
    int column = 0;
    const auto put = [&](auto value) { arm_state.bind(++column, value); };
    put(r.session_id);
    put(static_cast<std::int64_t>(r.measured_at.count()));
    put(static_cast<std::int64_t>(r.received_at.count()));
    for (const double q : r.q_rad) put(q);
    for (const double qd : r.qd_radps) put(qd);
    put(static_cast<std::int64_t>(r.last_command_sequence));
    put(static_cast<std::int64_t>(r.assisted));
    put(static_cast<std::int64_t>(r.throws_fired));
    put(static_cast<std::int64_t>(r.last_throw_number));
    put(r.last_verdict);
    put(r.last_closest_m);
    arm_state.run();
  }
  void write(const BallEstimateRecord& r) {
    int column = 0;
    const auto put = [&](auto value) { ball_estimate.bind(++column, value); };
    put(r.session_id);
    put(static_cast<std::int64_t>(r.estimate_at.count()));
    put(static_cast<std::int64_t>(r.received_at.count()));
    put(static_cast<std::int64_t>(r.throw_number));
    put(static_cast<std::int64_t>(r.valid));
    put(static_cast<std::int64_t>(r.in_flight));
    for (const double v : r.position_m) put(v);
    for (const double v : r.velocity_mps) put(v);
    for (const double v : r.covariance) put(v);
    ball_estimate.run();
  }
  void write(const ProvenanceRecord& r) { provenance.write(r); }
  void write(const TimeExchangeRecord& r) {
    time_exchange.bind(1, r.session_id).bind(2, r.request_sent.count()).bind(3, r.request_received.count());
    time_exchange.bind(4, r.reply_sent.count()).bind(5, r.reply_received.count()).run();
  }

  void reset_all() noexcept {
    command.reset();
    odometry.reset();
    input.reset();
    event.reset();
    localization.reset();
    ground_truth.reset();
    time_exchange.reset();
    haptic_sample.reset();
    arm_command.reset();
    arm_target.reset();
    arm_state.reset();
    ball_estimate.reset();
    provenance.reset();
  }

  Database db;
  Database checkpoint_db;  // the checkpoint thread's
  Statement command;
  Statement odometry;
  Statement input;
  Statement event;
  Statement localization;
  Statement ground_truth;
  Statement time_exchange;
  Statement haptic_sample;
  Statement arm_command;
  Statement arm_target;
  Statement arm_state;
  Statement ball_estimate;
  ProvenanceWriter provenance;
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
          for (std::size_t i = committed; i < end; ++i) std::visit([&](const auto& rec) { w.write(rec); }, batch[i]);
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
      w.reset_all();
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
        if (durable_ticket != 0) {
          ++stats_.durable_commits;
          durable_done_ = durable_ticket;
        }
      } else {
        ++stats_.failed_commits;
        stats_.last_error = error;
        std::fprintf(stderr, "leadtime-server: recorder: commit of %zu records failed, will retry: %s\n",
                     batch.size(), error.c_str());
        if (stop) {
          backlog_ = 0;
          stats_.dropped += batch.size();
          std::fprintf(stderr, "leadtime-server: recorder: %zu records could not be written at shutdown\n",
                       batch.size());
          batch.clear();
        }
      }
    }
    flushed_.notify_all();
    if (stop) return;
  }
}

}  // namespace leadtime::storage
