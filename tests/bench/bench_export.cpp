// Export benchmark (JSON lines): a database with 1,000,000 haptic samples
// (the widest stream, 1 kHz) of one trial, exported to zipped CSV, against
// the sqlite3 shell's CSV of the same rows (`sqlite3 -csv -header`).
//
//   build/tests/bench_export [--rows N] [--repeat R]
//
// Each export runs in a process of its own, so its peak resident memory
// (getrusage of the child) is the export's alone. Targets: export ≤ 3 s and
// ≤ 1.5 × the sqlite3 shell's time, zip included.

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "server/export/exporter.hpp"
#include "server/storage/database.hpp"
#include "server/storage/migrations.hpp"
#include "tests/support/zip_reader.hpp"

namespace {

namespace fs = std::filesystem;
using leadtime::server::exports::ExportProgress;
using leadtime::server::exports::ExportRequest;
using leadtime::server::exports::Format;
using leadtime::server::exports::Scope;
using leadtime::storage::Database;
using leadtime::storage::Statement;

constexpr std::int64_t t0_ns = 1'765'550'000'000'000'000;  // a December 2025 afternoon
constexpr std::int64_t period_ns = 1'000'000;              // 1 kHz

// One operator's hand on the device, seeded: slow sweeps with a tremor and
// sensor noise; a virtual handle lagging it through the coupling; the
// environment's spring and damping; the command the handle gives.
void fill_database(const std::string& path, std::int64_t rows) {
  Database db(path);
  (void)leadtime::storage::apply_migrations(db, LEADTIME_MIGRATIONS_DIR);
  const std::int64_t end_ns = t0_ns + (rows - 1) * period_ns;
  db.exec(
      "INSERT INTO sessions(id, name, kind, agent, status, virtual_delay_ms) VALUES (1, 'bench', 'driving', "
      "'127.0.0.1:7100', 'ended', 100);"
      "INSERT INTO studies(id, name, protocol_name, protocol_json, seed) VALUES (1, 'bench', 'driving', '{}', 1);"
      "INSERT INTO subjects(id, study_id, code) VALUES (1, 1, 'B01');"
      "INSERT INTO study_sessions(id, study_id, subject_id, state, square_row, condition_order, seed, session_id, "
      "started_at, ended_at) VALUES (1, 1, 1, 'completed', 0, '[\"forces\"]', 1, 1, '2026-12-12T09:00:00.000Z', "
      "'2026-12-12T10:00:00.000Z');"
      "INSERT INTO blocks(id, study_session_id, position, kind, condition, system, interface) VALUES "
      "(1, 1, 0, 'condition', 'forces', 'forces', 'haptic');");
  {
    Statement trial(db,
                    "INSERT INTO trials(id, block_id, number, set_number, recorded, state, started_at_ns, "
                    "ended_at_ns, outcome) VALUES (1, 1, 1, 1, 1, 'completed', ?, ?, '{\"completion_s\":1000}')");
    trial.bind(1, t0_ns).bind(2, end_ns).run();
  }
  leadtime::storage::Transaction tx(db);
  Statement h(db,
              "INSERT INTO haptic_samples VALUES (1, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, 0, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, "
              "?, ?, ?, ?, ?, ?)");
  std::mt19937_64 rng(42);
  std::normal_distribution<double> noise(0.0, 2e-5);  // [m] sensor noise
  constexpr double dt = 1e-3;
  double hx = 0, hy = 0, hz = 0, px = 0, py = 0, pz = 0;
  for (std::int64_t i = 0; i < rows; ++i) {
    const double t = static_cast<double>(i) * dt;
    const double x = 0.03 * std::sin(0.7 * t) + 0.002 * std::sin(9.0 * t) + noise(rng);
    const double y = 0.04 * std::sin(0.31 * t + 1.0) + 0.001 * std::sin(11.0 * t) + noise(rng);
    const double z = 0.01 * std::cos(0.2 * t) + noise(rng);
    const double vx = (x - px) / dt, vy = (y - py) / dt, vz = (z - pz) / dt;
    px = x, py = y, pz = z;
    // Handle follows the device through the coupling (first-order lag).
    hx += (x - hx) * 0.2, hy += (y - hy) * 0.2, hz += (z - hz) * 0.2;
    const double cfx = 400.0 * (hx - x), cfy = 400.0 * (hy - y), cfz = 400.0 * (hz - z);
    const double efx = -150.0 * hx - 2.0 * vx, efy = -120.0 * hy - 2.0 * vy, efz = -50.0 * hz;
    const int collisions = static_cast<int>(rng() % 64 == 0);
    const double ofx = collisions != 0 ? 0.3 * std::sin(t) : 0.0, ofy = collisions != 0 ? 0.2 * std::cos(t) : 0.0;
    const bool spin = hy < -0.035;
    const double speed = std::clamp(hy * 25.0, -0.5, 1.0), curvature = hx * 40.0, turn = spin ? hx * 20.0 : 0.0;
    int c = 1;
    h.bind(c++, t0_ns + i * period_ns);
    h.bind(c++, i);
    for (const double v : {x, y, z, vx, vy, vz}) h.bind(c++, v);
    h.bind(c++, std::int64_t{(i / 5000) % 2});  // buttons
    h.bind(c++, std::int64_t{1});               // engaged
    for (const double v : {hx, hy, hz, efx, efy, efz, cfx, cfy, cfz, ofx, ofy}) h.bind(c++, v);
    h.bind(c++, std::int64_t{collisions});
    h.bind(c++, std::string_view(spin ? "spin" : "arc"));
    for (const double v : {speed, curvature, turn}) h.bind(c++, v);
    h.run();
  }
  tx.commit();
  db.exec("PRAGMA wal_checkpoint(TRUNCATE)");
}

struct ChildRun {
  double seconds = 0;
  double cpu_s = 0;
  double peak_rss_mb = 0;
  int status = -1;
};

// Runs `argv` with stdout to `out` (if given), timing it and taking its rusage.
ChildRun run(const std::vector<std::string>& argv, const std::string& out = "") {
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const auto start = std::chrono::steady_clock::now();
  const pid_t pid = fork();
  if (pid == 0) {
    if (!out.empty()) {
      const int fd = open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (fd < 0 || dup2(fd, 1) < 0) _exit(127);
      close(fd);
    }
    execvp(args[0], args.data());
    _exit(127);
  }
  ChildRun r;
  int status = 0;
  rusage usage{};
  wait4(pid, &status, 0, &usage);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  r.cpu_s = static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
            static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec) * 1e-6;
  r.peak_rss_mb = static_cast<double>(usage.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

int export_child(const std::string& db, const std::string& zip) {
  ExportProgress progress;
  try {
    (void)leadtime::server::exports::write_export(db, ExportRequest{Scope::trial, 1, Format::csv}, zip, progress);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_export: %s\n", e.what());
    return 1;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 4 && std::string(argv[1]) == "--child-export") return export_child(argv[2], argv[3]);
  std::int64_t rows = 1'000'000;
  int repeat = 3;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    if (flag == "--rows") {
      rows = std::atoll(argv[i + 1]);
    } else if (flag == "--repeat") {
      repeat = std::atoi(argv[i + 1]);
    }
  }
  if (rows < 1 || repeat < 1 || argc % 2 == 0) {
    std::fprintf(stderr, "usage: bench_export [--rows N (>= 1)] [--repeat R (>= 1)]\n");
    return 2;
  }
  const fs::path dir = fs::temp_directory_path() / ("leadtime-bench-export-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string db = (dir / "bench.db").string();
  const std::string zip = (dir / "export.zip").string();
  const std::string csv = (dir / "sqlite3.csv").string();

  // What else the machine was doing: the export's wall time depends on it.
  double load_at_start = -1;
  if (std::FILE* f = std::fopen("/proc/loadavg", "r")) {
    if (std::fscanf(f, "%lf", &load_at_start) != 1) load_at_start = -1;
    std::fclose(f);
  }
  auto start = std::chrono::steady_clock::now();
  fill_database(db, rows);
  const double build_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("{\"bench\":\"export_database\",\"rows\":%lld,\"build_s\":%.3f,\"db_bytes\":%llu}\n",
              static_cast<long long>(rows), build_s, static_cast<unsigned long long>(fs::file_size(db)));
  std::fflush(stdout);

  const std::string query = "SELECT * FROM haptic_samples WHERE session_id = 1 AND at_ns BETWEEN " +
                            std::to_string(t0_ns) + " AND " + std::to_string(t0_ns + (rows - 1) * period_ns) +
                            " ORDER BY at_ns";
  std::vector<double> ours, theirs, rss, cpu, their_cpu;
  for (int i = 0; i < repeat; ++i) {
    // Alternated, so neither always finds the page cache warmer.
    const ChildRun s = run({"sqlite3", "-csv", "-header", db, query}, csv);
    const ChildRun e = run({"/proc/self/exe", "--child-export", db, zip});
    if (s.status != 0 || e.status != 0) {
      std::fprintf(stderr, "bench_export: %s failed (exit %d)\n", s.status != 0 ? "sqlite3" : "the export",
                   s.status != 0 ? s.status : e.status);
      fs::remove_all(dir);
      return 1;
    }
    theirs.push_back(s.seconds);
    their_cpu.push_back(s.cpu_s);
    ours.push_back(e.seconds);
    rss.push_back(e.peak_rss_mb);
    cpu.push_back(e.cpu_s);
  }

  // The export holds every row: its manifest's count, and its CSV's size.
  leadtime::test::ZipReader reader(zip);
  const auto manifest = nlohmann::json::parse(reader.read("manifest.json"));
  std::uint64_t exported_rows = 0;
  for (const auto& f : manifest["files"]) {
    if (f["name"] == "haptic_samples.csv") exported_rows = f["rows"];
  }
  const auto zip_bytes = fs::file_size(zip);
  const auto csv_bytes = fs::file_size(csv);
  const double export_s = median(ours), sqlite_s = median(theirs), ratio = export_s / sqlite_s;
  const double peak = *std::max_element(rss.begin(), rss.end());
  std::string runs;
  for (const double v : ours) {
    char text[32];
    std::snprintf(text, sizeof text, "%s%.3f", runs.empty() ? "" : ",", v);
    runs += text;
  }
  std::printf(
      "{\"bench\":\"export_csv_zip\",\"rows\":%llu,\"export_s\":%.3f,\"export_s_runs\":[%s],\"cpu_s\":%.3f,"
      "\"peak_rss_mb\":%.1f,\"zip_bytes\":%llu,\"target_s\":3.0,\"meets_target\":%s}\n",
      static_cast<unsigned long long>(exported_rows), export_s, runs.c_str(), median(cpu), peak,
      static_cast<unsigned long long>(zip_bytes), export_s <= 3.0 ? "true" : "false");
  std::printf("{\"bench\":\"sqlite3_csv\",\"rows\":%lld,\"sqlite3_s\":%.3f,\"cpu_s\":%.3f,\"csv_bytes\":%llu}\n",
              static_cast<long long>(rows), sqlite_s, median(their_cpu), static_cast<unsigned long long>(csv_bytes));
  // The CPU ratio does not depend on what else the machine is running.
  std::printf(
      "{\"bench\":\"export_vs_sqlite3\",\"ratio\":%.3f,\"cpu_ratio\":%.3f,\"target_ratio\":1.5,"
      "\"meets_target\":%s,\"load_average\":%.2f}\n",
      ratio, median(cpu) / median(their_cpu), ratio <= 1.5 ? "true" : "false", load_at_start);
  fs::remove_all(dir);
  return exported_rows == static_cast<std::uint64_t>(rows) ? 0 : 1;
}
