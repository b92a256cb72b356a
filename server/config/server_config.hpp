#pragma once

#include <chrono>
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>

#include "server/haptics/force_laws.hpp"
#include "server/haptics/handle_mapping.hpp"
#include "shared/core/endpoint.hpp"
#include "shared/haptics/virtual_coupling.hpp"
#include "shared/link/link_profile.hpp"
#include "shared/models/diff_drive.hpp"

namespace leadtime::server {

// The haptics thread of each session and its force laws (thesis §3.2–3.3).
struct HapticsConfig {
  double rate_hz = 1000.0;
  int realtime_priority = 80;  // SCHED_FIFO; 0 runs at normal priority
  haptics::HandleMapping mapping;
  haptics::DrivingForceParams forces;
  haptics::CouplingParams coupling;
  double handle_mass_kg = 0.1;
  std::chrono::milliseconds device_timeout{20};  // no device sample this long: the bridge has gone
  // Obstacle force (eq. 3.6–3.8), when a world map is loaded.
  double obstacle_gain_n_m2 = 2e-5;  // k_obstacle [N·m²]
  int speed_samples = 40;
  int curvature_samples = 40;
};

// A catching session (a room with an arm, docs/catching.md).
struct CatchingConfig {
  // The operator is told when automatic catching moves the arm (the console
  // turns the can green); false for the thesis's uninformed subjects.
  bool informed = true;
};

// The consoles of each session (docs/sessions.md#consoles): observers
// (without the join token) never take an operator's slot.
struct ConsolesConfig {
  std::size_t operators_per_session = 8;
  std::size_t observers_per_session = 32;
  std::size_t observers_per_address = 8;  // of one session, from one client address
  // An observer whose frame has waited this long to be written (it does not
  // read) is closed.
  std::chrono::milliseconds slow_observer_timeout{3000};
};

struct ServerConfig {
  std::string http_address = "127.0.0.1";
  int http_port = 8080;  // 0: any free port (printed at start)
  std::filesystem::path db_path = "var/leadtime.db";
  Endpoint agent{"127.0.0.1", 7100};
  std::filesystem::path web_root;        // built console (web/dist)
  std::filesystem::path migrations_dir;  // numbered .sql files
  std::filesystem::path protocols_dir;   // study protocol templates (docs/protocols.md)
  std::filesystem::path exports_dir;     // data exports (docs/export.md); empty: exports/ beside the database
  double command_rate_hz = 20.0;
  double stream_rate_hz = 60.0;
  double time_sync_rate_hz = 4.0;
  std::filesystem::path key_file;  // the link key shared with the agents (required)
  // The experimenter's API token (docs/access.md); empty: experimenter.token
  // beside the database, made at the first start.
  std::filesystem::path experimenter_token_file;
  // Anyone may create and operate sessions, without tokens: a demo or a
  // practice room, never a study.
  bool open_practice = false;
  // Emulated network, for trying a link without having it: what the server
  // sends, and what it receives (for an agent that cannot emulate its side).
  std::optional<link::LinkProfile> emulate_to_agent;
  std::optional<link::LinkProfile> emulate_from_agent;
  std::chrono::milliseconds virtual_delay{100};  // fixed, or where adaptive starts
  // Adaptive τv: the measured one-way delay's 99th percentile plus a margin,
  // within bounds, changed at most at max_virtual_delay_rate.
  bool adaptive_virtual_delay = false;
  std::chrono::milliseconds virtual_delay_margin{20};
  std::chrono::milliseconds min_virtual_delay{20};
  std::chrono::milliseconds max_virtual_delay{2000};
  double max_virtual_delay_rate = 0.02;  // [s of τv change per s]
  std::chrono::milliseconds link_timeout{500};   // no odometry this long: link down
  std::chrono::milliseconds input_timeout{1000}; // no operator input this long: command zero
  drive::Params robot;
  // Low-pass time constants of the predictor's two correction channels.
  std::chrono::duration<double> odometry_filter{0.10};
  std::chrono::duration<double> laser_filter{0.50};
  HapticsConfig haptics;
  CatchingConfig catching;
  ConsolesConfig consoles;
  // The world map of the robot's site (obstacle forces, the console's scene); empty: none.
  std::filesystem::path map_path;
};

// Where exports are written: exports_dir, or exports/ beside the database file.
[[nodiscard]] std::filesystem::path exports_folder(const ServerConfig& config);

// The defaults, with the folders this build was configured with.
[[nodiscard]] ServerConfig default_config();

// Reads a JSON config file over `base`: every key optional, unknown keys and
// wrong types refused. Throws leadtime::Error naming the file and field.
[[nodiscard]] ServerConfig load_config_file(const std::filesystem::path& path, ServerConfig base);

}  // namespace leadtime::server
