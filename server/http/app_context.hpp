#pragma once

#include <chrono>

#include "server/config/server_config.hpp"
#include "server/session/session_registry.hpp"
#include "server/storage/database.hpp"
#include "server/storage/recorder.hpp"
#include "server/world/site_world.hpp"

namespace leadtime::server::exports {
class ExportJobs;
}  // namespace leadtime::server::exports

namespace leadtime::server::experiments {
class StudyRepository;
class ScheduleRepository;
class StudyRuns;
class AnalysisWorker;
}  // namespace leadtime::server::experiments

namespace leadtime::server {

class AccessTokens;

// What every HTTP and WebSocket session of the server shares. Touched only
// from the io_context thread, except the recorder (thread-safe).
struct AppContext {
  const ServerConfig& config;
  SessionRegistry& sessions;
  storage::Recorder& recorder;
  int schema_version = 0;
  std::string experimenter_token{};  // docs/access.md
  storage::Database* db = nullptr;   // the server's connection (io thread), for reading records
  const SiteWorld* world = nullptr;  // the robot site's map; null when none is loaded
  experiments::StudyRepository* studies = nullptr;     // studies and subjects; null in tests that need none
  experiments::ScheduleRepository* schedule = nullptr;  // study sessions, trials, notes; null with studies
  experiments::StudyRuns* runs = nullptr;      // the study sessions running their trials
  exports::ExportJobs* exports = nullptr;      // data exports; null in tests that need none
  experiments::AnalysisWorker* analyses = nullptr;  // intent analyses off the io thread; null: none (503)
  AccessTokens* tokens = nullptr;  // observer tokens and watch links; null: only the experimenter's token admits
  std::chrono::steady_clock::time_point started = std::chrono::steady_clock::now();
};

}  // namespace leadtime::server
