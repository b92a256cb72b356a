#include "server/export/export_jobs.hpp"

#include <minizip/unzip.h>

#include <algorithm>
#include <regex>
#include <spdlog/spdlog.h>

#include "shared/core/error.hpp"

namespace leadtime::server::exports {
namespace {

using nlohmann::json;

std::string file_name(std::int64_t id, const ExportRequest& r) {
  return std::to_string(id) + "-" + std::string(scope_name(r.scope)) + "-" + std::to_string(r.id) + ".zip";
}

std::filesystem::path part_path(const std::filesystem::path& zip) {
  std::filesystem::path p = zip;
  p += ".part";
  return p;
}

// The manifest of a finished export, or nothing if it cannot be read.
std::optional<json> read_manifest(const std::filesystem::path& zip) {
  unzFile uf = unzOpen64(zip.c_str());
  if (uf == nullptr) return std::nullopt;
  std::optional<json> manifest;
  if (unzLocateFile(uf, "manifest.json", 1) == UNZ_OK && unzOpenCurrentFile(uf) == UNZ_OK) {
    // A manifest is a few kilobytes; more is not one of ours.
    constexpr std::size_t limit = 1 << 20;
    std::string text;
    char buf[8192];
    int n = 0;
    while ((n = unzReadCurrentFile(uf, buf, sizeof buf)) > 0 && text.size() < limit)
      text.append(buf, static_cast<std::size_t>(n));
    if (unzCloseCurrentFile(uf) == UNZ_OK && n == 0) {
      try {
        manifest = json::parse(text);
      } catch (const json::exception&) {
        manifest.reset();
      }
    }
  }
  unzClose(uf);
  return manifest;
}

}  // namespace

ExportJobs::ExportJobs(std::string db_path, std::filesystem::path exports_dir, ZipOptions options)
    : db_path_(std::move(db_path)), dir_(std::move(exports_dir)), options_(options), db_(db_path_) {
  prepare_folder(dir_);
  scan();
}

void ExportJobs::prepare_folder(const std::filesystem::path& exports_dir) {
  std::error_code ec;
  std::filesystem::create_directories(exports_dir, ec);
  if (ec || !std::filesystem::is_directory(exports_dir)) {
    throw Error("exports folder '" + exports_dir.string() + "': cannot create it" + (ec ? ": " + ec.message() : ""));
  }
}

ExportJobs::~ExportJobs() {
  for (auto& job : jobs_) job->progress.cancel.store(true);
  for (auto& job : jobs_) {
    if (job->thread.joinable()) job->thread.join();
  }
}

void ExportJobs::scan() {
  static const std::regex finished(R"(([0-9]{1,18})-(study|study_session|trial)-([0-9]{1,18})\.zip(\.part)?)");
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir_, ec)) {
    std::smatch m;
    const std::string name = entry.path().filename().string();
    if (!entry.is_regular_file() || !std::regex_match(name, m, finished)) continue;
    auto job = std::make_unique<Job>();
    job->id = std::stoll(m[1]);
    job->request.scope = *parse_scope(m[2].str());
    job->request.id = std::stoll(m[3]);
    job->path = dir_ / (m[1].str() + "-" + m[2].str() + "-" + m[3].str() + ".zip");
    if (m[4].matched) {
      std::filesystem::remove(entry.path(), ec);
      job->error = "interrupted: the server stopped while the export was being written";
      job->state.store(State::failed);
    } else if (const auto manifest = read_manifest(entry.path())) {
      const auto format = parse_format(manifest->value("format", ""));
      job->request.format = format.value_or(Format::csv);
      const auto rows = manifest->value("rows", std::uint64_t{0});
      job->progress.rows_done.store(rows);
      job->progress.rows_total.store(rows);
      job->progress.bytes.store(entry.file_size(ec));
      job->state.store(State::done);
    } else {
      spdlog::warn("exports: {} is not a readable export; left alone", entry.path().string());
      continue;
    }
    next_id_ = std::max(next_id_, job->id + 1);
    jobs_.push_back(std::move(job));
  }
  if (ec) throw Error("exports folder '" + dir_.string() + "': cannot list it: " + ec.message());
  std::sort(jobs_.begin(), jobs_.end(), [](const auto& a, const auto& b) { return a->id < b->id; });
}

json ExportJobs::start(const ExportRequest& request) {
  if (!scope_exists(db_, request.scope, request.id)) {
    throw ExportError(ExportError::Kind::not_found,
                      "no " + std::string(scope_name(request.scope)) + " " + std::to_string(request.id));
  }
  // A finished export's thread has returned: joining it frees it at once.
  for (auto& j : jobs_) {
    if (j->state.load() != State::running && j->thread.joinable()) j->thread.join();
  }
  const auto running =
      std::count_if(jobs_.begin(), jobs_.end(), [](const auto& j) { return j->state.load() == State::running; });
  if (static_cast<std::size_t>(running) >= running_limit) {
    throw ExportError(ExportError::Kind::busy,
                      std::to_string(running) + " exports are running, the most at once; try again when one is done");
  }
  auto job = std::make_unique<Job>();
  job->id = next_id_++;
  job->request = request;
  job->path = dir_ / file_name(job->id, request);
  Job* const j = job.get();
  jobs_.push_back(std::move(job));
  j->thread = std::thread([this, j] {
    const std::filesystem::path part = part_path(j->path);
    std::error_code ec;
    try {
      (void)write_export(db_path_, j->request, part, j->progress, options_);
      std::filesystem::rename(part, j->path);
      j->progress.bytes.store(std::filesystem::file_size(j->path, ec));
      j->state.store(State::done);
    } catch (const std::exception& e) {
      std::filesystem::remove(part, ec);
      j->error = e.what();
      j->state.store(State::failed);
    }
  });
  return view(*j);
}

const ExportJobs::Job* ExportJobs::find(std::int64_t id) const {
  const auto it = std::find_if(jobs_.begin(), jobs_.end(), [id](const auto& j) { return j->id == id; });
  return it == jobs_.end() ? nullptr : it->get();
}

json ExportJobs::view(const Job& job) const {
  const State state = job.state.load();
  const std::string url = "/api/exports/" + std::to_string(job.id);
  json j{{"id", job.id},
         {"scope", scope_name(job.request.scope)},
         {"scope_id", job.request.id},
         {"format", format_name(job.request.format)},
         {"state", state == State::running ? "running"
                   : state == State::done  ? "done"
                                           : "failed"},
         {"rows_done", job.progress.rows_done.load()},
         {"rows_total", job.progress.rows_total.load()},
         {"bytes", job.progress.bytes.load()},
         {"url", url},
         {"file", url + "/file"}};
  if (state == State::failed) j["error"] = job.error;
  return j;
}

json ExportJobs::list_json() const {
  json list = json::array();
  for (const auto& job : jobs_) list.push_back(view(*job));
  return json{{"exports", list}};
}

std::optional<json> ExportJobs::job_json(std::int64_t id) const {
  const Job* job = find(id);
  if (job == nullptr) return std::nullopt;
  return view(*job);
}

ExportJobs::File ExportJobs::file(std::int64_t id) const {
  const Job* job = find(id);
  if (job == nullptr) return {};
  File f;
  const State state = job->state.load();
  f.state = state == State::running ? FileState::running : state == State::done ? FileState::ready : FileState::failed;
  f.path = job->path;
  f.download_name = "leadtime-" + std::string(scope_name(job->request.scope)) + "-" + std::to_string(job->request.id) +
                    (job->request.format == Format::csv ? "" : "-jsonl") + ".zip";
  if (state == State::failed) f.error = job->error;
  return f;
}

}  // namespace leadtime::server::exports
