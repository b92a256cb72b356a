#include "server/storage/provenance_row.hpp"

namespace leadtime::storage {

ProvenanceWriter::ProvenanceWriter(Database& db)
    : upsert_(db,
              "INSERT INTO session_provenance(session_id, server_version, config_sha256, tau_v_ms, link, input_device, "
              "stereo_mode, recorded_at) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, "
              "strftime('%Y-%m-%dT%H:%M:%fZ', ?8 / 1e9, 'unixepoch')) "
              "ON CONFLICT(session_id) DO UPDATE SET server_version = excluded.server_version, "
              "config_sha256 = excluded.config_sha256, tau_v_ms = excluded.tau_v_ms, link = excluded.link, "
              "input_device = excluded.input_device, stereo_mode = excluded.stereo_mode, "
              "recorded_at = excluded.recorded_at") {}

void ProvenanceWriter::write(const ProvenanceRecord& r) {
  upsert_.bind(1, r.session_id).bind(2, r.server_version).bind(3, r.config_sha256).bind(4, r.tau_v_ms);
  upsert_.bind(5, r.link_json);
  if (r.input_device.empty()) {
    upsert_.bind_null(6);
  } else {
    upsert_.bind(6, r.input_device);
  }
  if (r.stereo_mode.empty()) {
    upsert_.bind_null(7);
  } else {
    upsert_.bind(7, r.stereo_mode);
  }
  upsert_.bind(8, static_cast<std::int64_t>(r.at.count())).run();
}

}  // namespace leadtime::storage
