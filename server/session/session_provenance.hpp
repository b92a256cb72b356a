#pragma once

// What a session ran with (migrations/0007_provenance.sql): the server's
// version, the hash of its effective configuration, τv and the link
// settings, the operator's input device as last seen and the console's
// stereo mode. The first state is written when the session is made; each
// change goes to the recorder as the new row plus an `events` row of kind
// 'provenance' holding the state as JSON, so the history is kept.
// Io thread only.

#include <array>
#include <chrono>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "server/config/server_config.hpp"
#include "server/storage/recorder.hpp"

namespace leadtime::server {

// The console's stereo display modes (web/src/stereo_settings.js), and xr
// while it presents in a headset.
inline constexpr std::array<std::string_view, 6> stereo_modes = {"mono",     "anaglyph",   "side-by-side",
                                                                 "cross-eyed", "top-bottom", "xr"};

// What a console says about itself (the "client_info" WebSocket message).
struct ClientInfo {
  std::string stereo_mode;  // one of stereo_modes
  std::string client;       // which program: "console"
  std::string version;      // its version
};

// The link settings provenance keeps: the agent, the rates [Hz], timeouts
// [ms], the τv policy and the emulated links in their flag form (null: none).
[[nodiscard]] nlohmann::json link_settings_json(const ServerConfig& config, const Endpoint& agent);

class SessionProvenance {
 public:
  SessionProvenance(std::int64_t session_id, const ServerConfig& config, const Endpoint& agent,
                    storage::RecordSink& records);

  // The row as it stands, taken at `now` (server clock).
  [[nodiscard]] storage::ProvenanceRecord row(std::chrono::nanoseconds now) const;
  // The first state, as an event (whoever made the session wrote the row).
  void record_start(std::chrono::nanoseconds now);
  // The device an input came from: a console's `source`, or the bridge's
  // device from its hello (`via` says which). Recorded when it changes.
  void note_input_device(std::chrono::nanoseconds now, std::string_view device, std::string_view via);
  // A console's client_info; recorded when the stereo mode changes.
  void note_client(std::chrono::nanoseconds now, const ClientInfo& info);

  [[nodiscard]] const std::string& input_device() const noexcept { return input_device_; }
  [[nodiscard]] const std::string& stereo_mode() const noexcept { return stereo_mode_; }

 private:
  void record_change(std::chrono::nanoseconds now, nlohmann::json detail);

  std::int64_t session_id_;
  std::string config_sha256_;
  double tau_v_ms_;
  std::string link_json_;
  std::string input_device_;
  std::string stereo_mode_;
  storage::RecordSink& records_;
};

}  // namespace leadtime::server
