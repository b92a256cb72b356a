// bench_recorder: ten sessions recording at once into one database, through
// the real storage::Recorder, against what plain SQLite can insert here.
//
//   build/tests/bench_recorder [--sessions N] [--seconds S] [--speedup K] [--dir DIR]
//
// Each session is a producer thread that hands the recorder what a session's
// io thread hands it: the haptic stream (1 kHz, the HapticSampleRecord row),
// commands and odometry (20 Hz), arm states and ball estimates (50 Hz), clock
// sync exchanges (4 Hz) and an event a second, every rate K times faster
// (default 10: ten sessions offer about 115,000 samples/s). The database is a
// migrated file in WAL mode with the server's settings.
//
// Then the ceiling: one prepared INSERT of the same haptic row, one
// transaction, a fresh database with the same settings, as fast as it goes.
//
// Prints JSON lines: "recorder" (offered and sustained samples/s, batch
// commit p50/p99/max, dropped), "ceiling" (rows/s) and "summary" with the
// ratio of the recorder's insert rate while committing to the ceiling.
// Targets: ≥ 100,000 samples/s sustained, p99 commit ≤ 50 ms, 0 dropped,
// ratio ≥ 0.5.

#include <sqlite3.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "server/storage/database.hpp"
#include "server/storage/migrations.hpp"
#include "server/storage/recorder.hpp"
#include "server/storage/stream_catalog.hpp"
#include "shared/core/error.hpp"

namespace {

using namespace leadtime;
using namespace std::chrono_literals;
using std::chrono::nanoseconds;
using Clock = std::chrono::steady_clock;
namespace fs = std::filesystem;

struct Options {
  int sessions = 10;
  double seconds = 10.0;
  double speedup = 10.0;
  double ceiling_seconds = 3.0;
  fs::path dir;
};

Options parse(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has_value = i + 1 < argc;
    if (a == "--sessions" && has_value) {
      o.sessions = std::atoi(argv[++i]);
      if (o.sessions < 1 || o.sessions > 100) throw Error("--sessions must be from 1 to 100");
    } else if (a == "--seconds" && has_value) {
      o.seconds = std::atof(argv[++i]);
      if (!(o.seconds >= 0.5 && o.seconds <= 600)) throw Error("--seconds must be from 0.5 to 600");
    } else if (a == "--speedup" && has_value) {
      o.speedup = std::atof(argv[++i]);
      if (!(o.speedup >= 0.1 && o.speedup <= 100)) throw Error("--speedup must be from 0.1 to 100");
    } else if (a == "--dir" && has_value) {
      o.dir = argv[++i];
    } else {
      throw Error("unknown argument '" + a + "' (--sessions N, --seconds S, --speedup K, --dir DIR)");
    }
  }
  if (o.dir.empty()) o.dir = fs::temp_directory_path() / ("leadtime-bench-recorder-" + std::to_string(::getpid()));
  return o;
}

void remove_database(const fs::path& path) {
  for (const char* suffix : {"", "-wal", "-shm"}) fs::remove(path.string() + suffix);
}

// A migrated database with `sessions` session rows, ids 1…sessions.
void prepare_database(const fs::path& path, int sessions) {
  remove_database(path);
  storage::Database db(path.string());
  (void)storage::apply_migrations(db, LEADTIME_MIGRATIONS_DIR);
  for (int id = 1; id <= sessions; ++id) {
    db.exec("INSERT INTO sessions(id, name, kind, agent, status, virtual_delay_ms) VALUES (" + std::to_string(id) +
            ", 'bench', 'catching', '127.0.0.1:" + std::to_string(7100 + id) + "', 'active', 100)");
  }
}

storage::HapticSampleRecord haptic_sample(std::int64_t session, std::uint64_t n, nanoseconds at) {
  const double t = static_cast<double>(n) * 1e-3;
  storage::HapticSampleRecord r;
  r.session_id = session;
  r.at = at;
  r.device_sequence = n;
  r.device_position_m = {0.01 * t, 0.02, -0.01};
  r.device_velocity_mps = {0.1, 0.0, 0.0};
  r.buttons = 1;
  r.engaged = true;
  r.handle_position_m = {0.011 * t, 0.021, -0.01};
  r.environment_force_n = {0.5, -0.2, 0.0};
  r.coupling_force_n = {-0.4, 0.1, 0.0};
  r.obstacle_fx_n = 0.05;
  r.obstacle_fy_n = -0.02;
  r.collision_points = static_cast<std::uint32_t>(n % 7);
  r.speed_mps = 0.8;
  r.curvature_per_m = -0.3;
  return r;
}

// One session's streams: how many of each are due by session time `t_ms`.
struct Streams {
  std::int64_t session = 0;
  std::uint64_t haptic = 0, command = 0, arm = 0, exchange = 0, event = 0;
  std::uint64_t produced = 0;
  std::uint64_t refused = 0;

  void emit_until(storage::Recorder& rec, std::uint64_t t_ms, nanoseconds wall_epoch) {
    const auto at = [&](std::uint64_t ms) { return wall_epoch + std::chrono::milliseconds(ms); };
    const auto put = [&](storage::Record r) {
      ++produced;
      if (!rec.record(std::move(r))) ++refused;
    };
    for (; haptic * 1 <= t_ms; ++haptic) put(haptic_sample(session, haptic, at(haptic)));
    for (; command * 50 <= t_ms; ++command) {
      put(storage::CommandRecord{session, command, at(command * 50), at(command * 50 + 100), 0.8, -0.3});
      put(storage::OdometryRecord{session, command, at(command * 50), at(command * 50 + 40), 1.0, 2.0, 0.3, 0.8, 0.1,
                                  command});
    }
    for (; arm * 20 <= t_ms; ++arm) {
      storage::ArmStateRecord s;
      s.session_id = session;
      s.measured_at = at(arm * 20);
      s.received_at = at(arm * 20 + 40);
      s.q_rad = {0.1, -0.5, 0.4, 0.0, 0.2, 0.0};
      s.last_command_sequence = arm;
      put(s);
      storage::BallEstimateRecord b;
      b.session_id = session;
      b.estimate_at = at(arm * 20);
      b.received_at = at(arm * 20 + 40);
      b.throw_number = static_cast<std::uint32_t>(arm / 100);
      b.valid = true;
      b.in_flight = true;
      b.position_m = {4.0, 0.1, 1.5};
      b.velocity_mps = {-6.0, 0.0, 2.0};
      b.covariance.fill(1e-4);
      put(b);
    }
    for (; exchange * 250 <= t_ms; ++exchange) {
      put(storage::TimeExchangeRecord{session, at(exchange * 250), at(exchange * 250 + 20), at(exchange * 250 + 21),
                                      at(exchange * 250 + 40)});
    }
    for (; event * 1000 <= t_ms; ++event) put(storage::EventRecord{session, at(event * 1000), "bench", "tick"});
  }
};

struct RecorderRun {
  std::uint64_t produced = 0;
  std::uint64_t refused = 0;
  double producing_s = 0.0;
  double until_flushed_s = 0.0;
  std::int64_t rows_in_db = 0;
  storage::RecorderStats stats;
};

std::int64_t count_rows(const fs::path& path) {
  storage::Database db(path.string());
  std::int64_t total = 0;
  for (const char* table : {"haptic_samples", "commands", "odometry", "arm_states", "ball_estimates",
                            "time_exchanges", "events"}) {
    storage::Statement q(db, std::string("SELECT COUNT(*) FROM ") + table);
    if (q.step()) total += q.column_int(0);
  }
  return total;
}

RecorderRun run_recorder(const Options& o, const fs::path& path) {
  prepare_database(path, o.sessions);
  RecorderRun out;
  storage::Recorder recorder(path.string());
  std::vector<Streams> streams(static_cast<std::size_t>(o.sessions));
  std::vector<std::thread> producers;
  const auto start = Clock::now();
  const auto wall_epoch = std::chrono::duration_cast<nanoseconds>(std::chrono::system_clock::now().time_since_epoch());
  const auto run_for = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(o.seconds));
  for (int i = 0; i < o.sessions; ++i) {
    producers.emplace_back([&, i] {
      Streams& s = streams[static_cast<std::size_t>(i)];
      s.session = i + 1;
      // Wakes each wall millisecond, as an io thread draining its rings would, and hands over what is due.
      for (auto next = start; next - start < run_for; next += 1ms) {
        std::this_thread::sleep_until(next);
        const double elapsed_ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
        s.emit_until(recorder, static_cast<std::uint64_t>(elapsed_ms * o.speedup), wall_epoch);
      }
    });
  }
  for (auto& t : producers) t.join();
  out.producing_s = std::chrono::duration<double>(Clock::now() - start).count();
  recorder.flush();
  out.until_flushed_s = std::chrono::duration<double>(Clock::now() - start).count();
  out.stats = recorder.stats();
  for (const auto& s : streams) {
    out.produced += s.produced;
    out.refused += s.refused;
  }
  out.rows_in_db = count_rows(path);
  return out;
}

void bind_haptic(sqlite3_stmt* st, const storage::HapticSampleRecord& r) {
  int column = 0;
  const auto integer = [&](std::int64_t v) { sqlite3_bind_int64(st, ++column, v); };
  const auto real = [&](double v) { sqlite3_bind_double(st, ++column, v); };
  const auto vec = [&](const storage::HapticSampleRecord::Vec& v) {
    for (const double x : v) real(x);
  };
  integer(r.session_id);
  integer(r.at.count());
  integer(static_cast<std::int64_t>(r.device_sequence));
  vec(r.device_position_m);
  vec(r.device_velocity_mps);
  integer(r.buttons);
  integer(r.engaged);
  integer(r.rotate_mode);
  vec(r.handle_position_m);
  vec(r.environment_force_n);
  vec(r.coupling_force_n);
  real(r.obstacle_fx_n);
  real(r.obstacle_fy_n);
  integer(r.collision_points);
  sqlite3_bind_text(st, ++column, r.spin ? "spin" : "arc", -1, SQLITE_STATIC);
  real(r.speed_mps);
  real(r.curvature_per_m);
  real(r.turn_rate_radps);
}

struct CeilingRun {
  std::uint64_t rows = 0;
  double seconds = 0.0;
};

// Plain SQLite: one statement, one transaction, the recorder's connection settings.
CeilingRun run_ceiling(const Options& o, const fs::path& path) {
  prepare_database(path, 1);
  storage::Database db(path.string());
  db.exec(storage::Recorder::connection_pragmas, "the recorder's pragmas");
  // The recorder's own statement for the haptic stream, bound by hand.
  const std::string insert = storage::insert_sql(*storage::find_table("haptic_samples"));
  sqlite3_stmt* st = nullptr;
  if (sqlite3_prepare_v2(db.handle(), insert.c_str(), -1, &st, nullptr) != SQLITE_OK) {
    throw Error(std::string("preparing the ceiling's insert: ") + sqlite3_errmsg(db.handle()));
  }
  const auto wall_epoch = std::chrono::duration_cast<nanoseconds>(std::chrono::system_clock::now().time_since_epoch());
  const auto limit = std::chrono::duration<double>(o.ceiling_seconds);
  CeilingRun out;
  const auto start = Clock::now();
  db.exec("BEGIN IMMEDIATE");
  for (;;) {
    bind_haptic(st, haptic_sample(1, out.rows, wall_epoch + std::chrono::milliseconds(out.rows)));
    if (sqlite3_step(st) != SQLITE_DONE) {
      const std::string what = sqlite3_errmsg(db.handle());
      sqlite3_finalize(st);
      throw Error("the ceiling's insert: " + what);
    }
    sqlite3_reset(st);
    ++out.rows;
    if (out.rows % 4096 == 0 && Clock::now() - start >= limit) break;
  }
  db.exec("COMMIT");
  out.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  sqlite3_finalize(st);
  return out;
}

double ms(nanoseconds d) { return std::chrono::duration<double, std::milli>(d).count(); }

}  // namespace

int main(int argc, char** argv) try {
  const Options o = parse(argc, argv);
  fs::create_directories(o.dir);
  const fs::path recorder_db = o.dir / "recorder.db";
  const fs::path ceiling_db = o.dir / "ceiling.db";

  const RecorderRun r = run_recorder(o, recorder_db);
  const auto& c = r.stats.commit_times;
  const double offered = static_cast<double>(r.produced) / r.producing_s;
  const double sustained = static_cast<double>(r.stats.written) / r.until_flushed_s;
  const double committing_s = std::chrono::duration<double>(c.total()).count();
  const double while_committing = committing_s > 0 ? static_cast<double>(r.stats.written) / committing_s : 0.0;
  const double p99_ms = ms(c.percentile(0.99));
  std::printf(
      "{\"record\":\"recorder\",\"sessions\":%d,\"seconds\":%.2f,\"speedup\":%.1f,\"produced\":%llu,"
      "\"written\":%llu,\"rows_in_db\":%lld,\"dropped\":%llu,\"refused\":%llu,\"failed_commits\":%llu,"
      "\"offered_samples_per_s\":%.0f,\"sustained_samples_per_s\":%.0f,\"batches\":%llu,\"mean_batch\":%.0f,"
      "\"commit_p50_ms\":%.2f,\"commit_p99_ms\":%.2f,\"commit_max_ms\":%.2f,\"writer_busy_fraction\":%.3f,"
      "\"insert_rate_while_committing_per_s\":%.0f}\n",
      o.sessions, r.producing_s, o.speedup, static_cast<unsigned long long>(r.produced),
      static_cast<unsigned long long>(r.stats.written), static_cast<long long>(r.rows_in_db),
      static_cast<unsigned long long>(r.stats.dropped), static_cast<unsigned long long>(r.refused),
      static_cast<unsigned long long>(r.stats.failed_commits), offered, sustained,
      static_cast<unsigned long long>(r.stats.commits),
      r.stats.commits > 0 ? static_cast<double>(r.stats.written) / static_cast<double>(r.stats.commits) : 0.0,
      ms(c.percentile(0.5)), p99_ms, ms(c.max()), committing_s / r.until_flushed_s, while_committing);
  std::fflush(stdout);
  remove_database(recorder_db);

  const CeilingRun ceiling = run_ceiling(o, ceiling_db);
  const double ceiling_rate = static_cast<double>(ceiling.rows) / ceiling.seconds;
  std::printf("{\"record\":\"ceiling\",\"rows\":%llu,\"seconds\":%.2f,\"rows_per_s\":%.0f}\n",
              static_cast<unsigned long long>(ceiling.rows), ceiling.seconds, ceiling_rate);
  remove_database(ceiling_db);
  fs::remove(o.dir);

  const double ratio = while_committing / ceiling_rate;
  const bool met = sustained >= 100'000 && p99_ms <= 50.0 && r.stats.dropped == 0 && ratio >= 0.5 &&
                   r.rows_in_db == static_cast<std::int64_t>(r.produced);
  std::printf(
      "{\"record\":\"summary\",\"sustained_samples_per_s\":%.0f,\"sustained_target\":100000,"
      "\"commit_p99_ms\":%.2f,\"commit_p99_target_ms\":50,\"dropped\":%llu,\"dropped_target\":0,"
      "\"ceiling_rows_per_s\":%.0f,\"recorder_to_ceiling\":%.3f,\"ratio_target\":0.5,\"all_rows_in_db\":%s,"
      "\"targets_met\":%s}\n",
      sustained, p99_ms, static_cast<unsigned long long>(r.stats.dropped), ceiling_rate, ratio,
      r.rows_in_db == static_cast<std::int64_t>(r.produced) ? "true" : "false", met ? "true" : "false");
  return met ? 0 : 1;
} catch (const std::exception& e) {
  std::fprintf(stderr, "bench_recorder: %s\n", e.what());
  return 2;
}
