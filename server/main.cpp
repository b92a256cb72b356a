// leadtime-server: the session server at the operator's site.

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/address.hpp>
#include <boost/asio/signal_set.hpp>
#include <iostream>
#include <spdlog/spdlog.h>

#include "server/config/server_config.hpp"
#include "server/experiments/analysis_worker.hpp"
#include "server/experiments/study_runs.hpp"
#include "server/experiments/schedule_repository.hpp"
#include "server/experiments/study_repository.hpp"
#include "server/export/export_jobs.hpp"
#include "server/http/access.hpp"
#include "server/http/access_tokens.hpp"
#include "server/http/app_context.hpp"
#include "server/http/listener.hpp"
#include "server/http/routes.hpp"
#include "server/session/session_registry.hpp"
#include "server/storage/database.hpp"
#include "server/storage/migrations.hpp"
#include "server/storage/recorder.hpp"
#include "server/world/site_world.hpp"
#include "shared/core/error.hpp"
#include "shared/core/program.hpp"
#include "shared/core/version.hpp"
#include "shared/link/link_profile.hpp"
#include "shared/protocol/link_key.hpp"

namespace {

using leadtime::Error;
using leadtime::server::ServerConfig;

struct Flags {
  std::string config_file, agent, db, web_root, migrations, address, link_key, link_emulation, virtual_delay, map;
  int http_port = 0;
  std::string protocols, exports;
  std::string token_file;
  bool open_practice = false;
  bool print_routes = false;
};

ServerConfig configure(const CLI::App& app, const Flags& flags) {
  const auto& [config_file, agent, db, web_root, migrations, address, link_key, link_emulation, virtual_delay, map,
               http_port, protocols, exports, token_file, open_practice, print_routes] = flags;
  ServerConfig config = leadtime::server::default_config();
  if (!config_file.empty()) config = leadtime::server::load_config_file(config_file, config);
  // Flags given on the command line win over the config file.
  if (app.count("--http-port") > 0) config.http_port = http_port;
  if (app.count("--http-address") > 0) config.http_address = address;
  if (app.count("--db") > 0) config.db_path = db;
  if (app.count("--agent") > 0) config.agent = leadtime::parse_endpoint(agent, "--agent");
  if (app.count("--web-root") > 0) config.web_root = web_root;
  if (app.count("--migrations") > 0) config.migrations_dir = migrations;
  if (app.count("--protocols") > 0) config.protocols_dir = protocols;
  if (app.count("--exports-dir") > 0) {
    if (exports.empty()) throw Error("--exports-dir: must not be empty (leave it out for exports/ beside the database)");
    config.exports_dir = exports;
  }
  if (app.count("--link-key") > 0) config.key_file = link_key;
  if (app.count("--map") > 0) config.map_path = map;
  if (app.count("--experimenter-token-file") > 0) config.experimenter_token_file = token_file;
  if (open_practice) config.open_practice = true;
  if (config.experimenter_token_file.empty()) {
    config.experimenter_token_file = config.db_path.parent_path() / "experimenter.token";
  }
  if (app.count("--virtual-delay") > 0) {
    if (virtual_delay == "adaptive") {
      config.adaptive_virtual_delay = true;
    } else {
      std::size_t used = 0;
      int ms = -1;
      try {
        ms = std::stoi(virtual_delay, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != virtual_delay.size() || ms < 0 || ms > 2000) {
        throw Error("--virtual-delay '" + virtual_delay + "': must be milliseconds from 0 to 2000, or 'adaptive'");
      }
      config.virtual_delay = std::chrono::milliseconds(ms);
      config.adaptive_virtual_delay = false;
    }
  }
  if (app.count("--link-emulation") > 0) config.emulate_to_agent = leadtime::link::LinkProfile::parse(link_emulation);
  if (config.key_file.empty()) {
    throw Error("no link key: give --link-key FILE or \"key_file\" in the config (make one with: "
                "head -c 32 /dev/urandom > FILE)");
  }
  return config;
}

int serve(const ServerConfig& config) {
  namespace asio = boost::asio;
  boost::system::error_code ec;
  const auto address = asio::ip::make_address(config.http_address, ec);
  if (ec) throw Error("http address '" + config.http_address + "' is not a numeric IP address");

  // The route table is checked before anything else: a route without a rule stops the start.
  (void)leadtime::server::server_routes();
  const auto key = leadtime::wire::LinkKey::load(config.key_file);
  // The map before the database: a bad one is refused before anything is written.
  std::unique_ptr<leadtime::server::SiteWorld> world;
  if (!config.map_path.empty()) world = leadtime::server::SiteWorld::load(config.map_path, config);
  // Likewise the exports folder.
  leadtime::server::exports::ExportJobs::prepare_folder(leadtime::server::exports_folder(config));
  leadtime::storage::Database db(config.db_path.string());
  const auto migrated = leadtime::storage::apply_migrations(db, config.migrations_dir);
  for (const auto& name : migrated.applied) spdlog::info("applied migration {}", name);

  leadtime::storage::Recorder recorder(config.db_path.string());
  // The recorder checkpoints the WAL on a thread of its own; a commit on the io thread must not.
  db.exec("PRAGMA wal_autocheckpoint=0", "database '" + config.db_path.string() + "': setting pragmas");
  // One thread runs every network session and timer, so they share state
  // without locks; the recorder has its own thread.
  asio::io_context ioc(1);
  leadtime::SystemClock clock;
  leadtime::server::SessionRegistry sessions(ioc, config, clock, key, recorder, db, world.get());
  leadtime::server::experiments::StudyRepository studies(
      db, leadtime::server::experiments::load_protocol_directory(config.protocols_dir));
  leadtime::server::experiments::ScheduleRepository schedule(db, studies);
  leadtime::server::AppContext app{config, sessions, recorder, migrated.schema_version};
  bool token_made = false;
  app.experimenter_token = leadtime::server::load_or_create_token(config.experimenter_token_file, token_made);
  app.studies = &studies;
  app.schedule = &schedule;
  app.db = &db;
  leadtime::server::experiments::StudyRuns runs(ioc, studies, schedule, sessions, recorder, clock, config.agent);
  app.runs = &runs;
  // Exports read with connections of their own, on threads of their own.
  leadtime::server::exports::ExportJobs exports(config.db_path.string(), leadtime::server::exports_folder(config));
  app.exports = &exports;
  // The intent analyses on a thread of their own, with a connection of their own.
  leadtime::server::experiments::AnalysisWorker analyses(ioc.get_executor(), config.db_path.string());
  app.analyses = &analyses;
  app.world = world.get();
  leadtime::server::AccessTokens access_tokens(db);
  app.tokens = &access_tokens;
  auto listener = std::make_shared<leadtime::server::Listener>(
      ioc, asio::ip::tcp::endpoint(address, static_cast<unsigned short>(config.http_port)), app);
  listener->run();

  asio::signal_set signals(ioc, SIGINT, SIGTERM);
  signals.async_wait([&](const boost::system::error_code&, int) {
    sessions.end_all();
    ioc.stop();
  });

  const auto local = listener->local_endpoint();
  std::error_code fs_ec;
  if (!std::filesystem::exists(config.web_root / "index.html", fs_ec)) {
    spdlog::warn("no console at {} (build it with scripts/setup.sh); the API works without it",
                 config.web_root.string());
  }
  spdlog::info("version {}: database {} (schema {}), default agent udp {}, virtual delay {} ms, exports in {}",
               leadtime::version_string, config.db_path.string(), migrated.schema_version, config.agent.to_string(),
               config.virtual_delay.count(), exports.folder().string());
  if (world) {
    spdlog::info("world map {}: room '{}', {} obstacles, robot radius {} m", config.map_path.string(),
                 world->map().room.name, world->map().obstacle_count(), config.robot.radius_m);
  }
  spdlog::info("experimenter token {}{} (send it as 'Authorization: Bearer TOKEN'){}", token_made ? "made in " : "in ",
               config.experimenter_token_file.string(),
               config.open_practice ? "; open practice: anyone may create and operate sessions" : "");
  if (config.emulate_to_agent) spdlog::info("emulating the link to agents: {}", config.emulate_to_agent->to_string());
  if (config.emulate_from_agent) {
    spdlog::info("emulating the link from agents: {}", config.emulate_from_agent->to_string());
  }
  std::cout << "leadtime-server listening on http://" << local.address().to_string() << ":" << local.port()
            << std::endl;
  ioc.run();
  recorder.flush();
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  leadtime::Program program("leadtime-server",
                            "leadtime-server: the Leadtime session server. Serves the operator console and the JSON "
                            "API,\ndrives robot agents over UDP, and records every command and measurement to "
                            "SQLite.\nFlags override the config file; the config file overrides the defaults.");
  CLI::App& app = program.flags();
  const ServerConfig defaults = leadtime::server::default_config();

  Flags f;
  f.agent = defaults.agent.to_string();
  f.db = defaults.db_path.string();
  f.web_root = defaults.web_root.string();
  f.migrations = defaults.migrations_dir.string();
  f.protocols = defaults.protocols_dir.string();
  f.address = defaults.http_address;
  f.http_port = defaults.http_port;
  app.add_option("--config", f.config_file, "JSON config file (see README: Configuration)")->check(CLI::ExistingFile);
  app.add_option("--http-port", f.http_port, "TCP port of the console and API (0: any free port)")
      ->check(CLI::Range(0, 65535))
      ->capture_default_str();
  app.add_option("--http-address", f.address, "address to serve on (numeric IP)")->capture_default_str();
  app.add_option("--db", f.db, "SQLite database file (created if missing)")->capture_default_str();
  app.add_option("--agent", f.agent, "UDP address HOST:PORT of the robot agent new sessions drive")
      ->capture_default_str();
  app.add_option("--link-key", f.link_key, "file with the link key shared with the agents (32 bytes or more)");
  app.add_option("--link-emulation", f.link_emulation,
                 "emulate the network on what the server sends: a preset (lan, intercontinental, geostationary) "
                 "and/or key=value items, e.g. 'delay=150ms,jitter=30ms,loss=0.02,seed=7'");
  app.add_option("--virtual-delay", f.virtual_delay,
                 "τv: milliseconds from issue to execution (default 100), or 'adaptive' (from the measured "
                 "one-way delay, so at most 1 % of commands arrive late)");
  app.add_option("--map", f.map,
                 "world map of the robot's site (obstacle forces, the console's scene), e.g. shared/data/maps/office.map; "
                 "format: docs/world-maps.md");
  app.add_option("--exports-dir", f.exports,
                 "folder of data exports (docs/export.md); default: exports/ beside the database file");
  app.add_option("--web-root", f.web_root, "folder of the built console")->capture_default_str();
  app.add_option("--migrations", f.migrations, "folder of numbered .sql migrations")->capture_default_str();
  app.add_option("--experimenter-token-file", f.token_file,
                 "file with the experimenter's API token, made at the first start if missing (default: "
                 "experimenter.token beside the database; docs/access.md)");
  app.add_flag("--open-practice", f.open_practice,
               "anyone may create and operate sessions without tokens (a demo or practice room, never a study)");
  app.add_flag("--print-routes", f.print_routes,
               "print every route of the API and the WebSockets with who may call it, as JSON, and exit "
               "(docs/access.md)");
  app.add_option("--protocols", f.protocols, "folder of study protocol templates (*.json, docs/protocols.md)")
      ->capture_default_str();
  return program.run(argc, argv, [&] {
    if (f.print_routes) {
      std::cout << leadtime::server::server_routes().to_json().dump(2) << "\n";
      return 0;
    }
    return serve(configure(app, f));
  });
}
