#include "server/session/session_provenance.hpp"

#include "server/config/config_digest.hpp"
#include "shared/core/version.hpp"

namespace leadtime::server {

using nlohmann::json;

namespace {

json profile_or_null(const std::optional<link::LinkProfile>& p) { return p ? json(p->to_string()) : json(); }

json text_or_null(const std::string& s) { return s.empty() ? json() : json(s); }

}  // namespace

json link_settings_json(const ServerConfig& c, const Endpoint& agent) {
  return json{
      {"agent", agent.to_string()},
      {"command_rate_hz", c.command_rate_hz},
      {"stream_rate_hz", c.stream_rate_hz},
      {"time_sync_rate_hz", c.time_sync_rate_hz},
      {"link_timeout_ms", c.link_timeout.count()},
      {"input_timeout_ms", c.input_timeout.count()},
      {"adaptive_virtual_delay", c.adaptive_virtual_delay},
      {"emulated_to_agent", profile_or_null(c.emulate_to_agent)},
      {"emulated_from_agent", profile_or_null(c.emulate_from_agent)},
  };
}

SessionProvenance::SessionProvenance(std::int64_t session_id, const ServerConfig& config, const Endpoint& agent,
                                     storage::RecordSink& records)
    : session_id_(session_id),
      config_sha256_(config_sha256(config)),
      tau_v_ms_(static_cast<double>(config.virtual_delay.count())),
      link_json_(link_settings_json(config, agent).dump()),
      records_(records) {}

storage::ProvenanceRecord SessionProvenance::row(std::chrono::nanoseconds now) const {
  return {session_id_, now, version_string, config_sha256_, tau_v_ms_, link_json_, input_device_, stereo_mode_};
}

void SessionProvenance::record_start(std::chrono::nanoseconds now) {
  record_change(now, json{{"change", "start"}, {"link", json::parse(link_json_)}});
}

void SessionProvenance::note_input_device(std::chrono::nanoseconds now, std::string_view device, std::string_view via) {
  if (device.empty() || device == input_device_) return;
  json detail{{"change", "input_device"}, {"via", via}, {"previous", text_or_null(input_device_)}};
  input_device_ = device;
  records_.record(row(now));
  record_change(now, std::move(detail));
}

void SessionProvenance::note_client(std::chrono::nanoseconds now, const ClientInfo& info) {
  if (info.stereo_mode == stereo_mode_) return;
  json detail{{"change", "stereo_mode"},
              {"previous", text_or_null(stereo_mode_)},
              {"client", info.client},
              {"client_version", info.version}};
  stereo_mode_ = info.stereo_mode;
  records_.record(row(now));
  record_change(now, std::move(detail));
}

// The event carries the whole state after the change, so each one reads on its own.
void SessionProvenance::record_change(std::chrono::nanoseconds now, json detail) {
  detail["server_version"] = version_string;
  detail["config_sha256"] = config_sha256_;
  detail["tau_v_ms"] = tau_v_ms_;
  detail["input_device"] = text_or_null(input_device_);
  detail["stereo_mode"] = text_or_null(stereo_mode_);
  records_.record(storage::EventRecord{session_id_, now, "provenance", detail.dump()});
}

}  // namespace leadtime::server
