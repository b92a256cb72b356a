#include "server/config/config_digest.hpp"

#include <openssl/evp.h>

#include <array>

#include "shared/core/error.hpp"

namespace leadtime::server {

using nlohmann::json;

namespace {

json optional_profile(const std::optional<link::LinkProfile>& p) { return p ? json(p->to_string()) : json(); }

long long ms(std::chrono::milliseconds d) { return static_cast<long long>(d.count()); }

}  // namespace

// A field added to ServerConfig belongs here too, or two set-ups that differ
// in it would share a hash.
json effective_config_json(const ServerConfig& c) {
  const HapticsConfig& h = c.haptics;
  return json{
      {"http_address", c.http_address},
      {"http_port", c.http_port},
      {"db_path", c.db_path.string()},
      {"agent", c.agent.to_string()},
      {"web_root", c.web_root.string()},
      {"migrations_dir", c.migrations_dir.string()},
      {"protocols_dir", c.protocols_dir.string()},
      {"command_rate_hz", c.command_rate_hz},
      {"stream_rate_hz", c.stream_rate_hz},
      {"time_sync_rate_hz", c.time_sync_rate_hz},
      {"key_file", c.key_file.string()},
      {"link_emulation", {{"to_agent", optional_profile(c.emulate_to_agent)},
                          {"from_agent", optional_profile(c.emulate_from_agent)}}},
      {"virtual_delay_ms", ms(c.virtual_delay)},
      {"adaptive_virtual_delay", c.adaptive_virtual_delay},
      {"virtual_delay_margin_ms", ms(c.virtual_delay_margin)},
      {"min_virtual_delay_ms", ms(c.min_virtual_delay)},
      {"max_virtual_delay_ms", ms(c.max_virtual_delay)},
      {"max_virtual_delay_rate", c.max_virtual_delay_rate},
      {"link_timeout_ms", ms(c.link_timeout)},
      {"input_timeout_ms", ms(c.input_timeout)},
      {"robot",
       {{"max_speed_mps", c.robot.max_speed_mps},
        {"max_accel_mps2", c.robot.max_accel_mps2},
        {"brake_decel_mps2", c.robot.brake_decel_mps2},
        {"max_turn_rate_radps", c.robot.max_turn_rate_radps},
        {"max_turn_accel_radps2", c.robot.max_turn_accel_radps2},
        {"max_curvature_per_m", c.robot.max_curvature_per_m},
        {"radius_m", c.robot.radius_m}}},
      {"odometry_filter_s", c.odometry_filter.count()},
      {"laser_filter_s", c.laser_filter.count()},
      {"haptics",
       {{"rate_hz", h.rate_hz},
        {"realtime_priority", h.realtime_priority},
        {"speed_scale_m_per_mps", h.mapping.speed_scale_m_per_mps},
        {"curvature_scale_m_per_inv_m", h.mapping.curvature_scale_m_per_inv_m},
        {"spring_x_n_per_m", h.forces.spring_x_n_per_m},
        {"spring_y_n_per_m", h.forces.spring_y_n_per_m},
        {"damping_n_s_per_m", h.forces.damping_n_s_per_m},
        {"zero_pull_n_per_m", h.forces.zero_pull_n_per_m},
        {"turn_rate_scale_m_per_radps", h.forces.turn_rate_scale_m_per_radps},
        {"rotate_entry_speed_mps", h.forces.rotate_entry_speed_mps},
        {"coupling_stiffness_n_per_m", h.coupling.stiffness_n_per_m},
        {"coupling_damping_n_s_per_m", h.coupling.damping_n_s_per_m},
        {"handle_mass_kg", h.handle_mass_kg},
        {"device_timeout_ms", ms(h.device_timeout)},
        {"obstacle_gain_n_m2", h.obstacle_gain_n_m2},
        {"speed_samples", h.speed_samples},
        {"curvature_samples", h.curvature_samples}}},
      {"catching", {{"informed", c.catching.informed}}},
      {"map", c.map_path.string()},
  };
}

std::string sha256_hex(const std::string& text) {
  std::array<unsigned char, EVP_MAX_MD_SIZE> digest{};
  unsigned int length = 0;
  if (EVP_Digest(text.data(), text.size(), digest.data(), &length, EVP_sha256(), nullptr) != 1) {
    throw Error("SHA-256 of the configuration failed (OpenSSL)");
  }
  static constexpr char hex[] = "0123456789abcdef";
  std::string out;
  out.reserve(2 * length);
  for (unsigned int i = 0; i < length; ++i) {
    out += hex[digest[i] >> 4];
    out += hex[digest[i] & 0x0f];
  }
  return out;
}

// nlohmann's objects keep their keys sorted and dump() writes no spaces:
// the same values always give the same text.
std::string config_sha256(const ServerConfig& config) { return sha256_hex(effective_config_json(config).dump()); }

}  // namespace leadtime::server
