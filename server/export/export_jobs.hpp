#pragma once

// Export jobs (docs/export.md): each export runs on a thread of its own,
// never the io thread, writing <exports dir>/<id>-<scope>-<scope_id>.zip
// (first as .zip.part, renamed when complete). The folder is the index: at
// start every finished file in it is listed again as a done export (its
// format and rows read from its manifest), and a .part left by a server
// that stopped mid-export is removed and listed as failed.

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "server/export/exporter.hpp"
#include "server/storage/database.hpp"

namespace leadtime::server::exports {

class ExportError : public std::runtime_error {
 public:
  enum class Kind : std::uint8_t { not_found, busy };
  ExportError(Kind kind, const std::string& message) : std::runtime_error(message), kind_(kind) {}
  [[nodiscard]] Kind kind() const noexcept { return kind_; }

 private:
  Kind kind_;
};

class ExportJobs {
 public:
  // Exports running at once; more are refused (busy) until one ends.
  static constexpr std::size_t running_limit = 2;

  // Creates `exports_dir` if needed and lists what it holds; throws
  // leadtime::Error naming the folder if it cannot.
  ExportJobs(std::string db_path, std::filesystem::path exports_dir, ZipOptions options = {});
  // Creates the folder if needed; throws leadtime::Error naming it if it
  // cannot (the server checks it before it writes anything).
  static void prepare_folder(const std::filesystem::path& exports_dir);
  // Cancels the exports still running and waits for their threads.
  ~ExportJobs();
  ExportJobs(const ExportJobs&) = delete;
  ExportJobs& operator=(const ExportJobs&) = delete;

  // The rest runs on one thread (the server's io thread).
  // Starts an export; throws ExportError when its study, study session or
  // trial does not exist, or too many are running.
  [[nodiscard]] nlohmann::json start(const ExportRequest& request);
  [[nodiscard]] nlohmann::json list_json() const;
  [[nodiscard]] std::optional<nlohmann::json> job_json(std::int64_t id) const;

  enum class FileState : std::uint8_t { unknown, running, failed, ready };
  struct File {
    FileState state = FileState::unknown;
    std::filesystem::path path;
    std::string download_name;  // leadtime-study-3.zip
    std::string error;          // why it failed
  };
  [[nodiscard]] File file(std::int64_t id) const;

  [[nodiscard]] const std::filesystem::path& folder() const noexcept { return dir_; }

 private:
  enum class State : int { running, done, failed };
  struct Job {
    std::int64_t id = 0;
    ExportRequest request;
    std::filesystem::path path;
    ExportProgress progress;
    std::atomic<State> state{State::running};
    std::string error;  // written before state turns failed
    std::thread thread;
  };
  void scan();
  [[nodiscard]] nlohmann::json view(const Job& job) const;
  [[nodiscard]] const Job* find(std::int64_t id) const;

  std::string db_path_;
  std::filesystem::path dir_;
  ZipOptions options_;
  storage::Database db_;  // for the io thread's existence checks
  std::vector<std::unique_ptr<Job>> jobs_;
  std::int64_t next_id_ = 1;
};

}  // namespace leadtime::server::exports
