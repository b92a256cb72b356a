#include "server/config/server_config.hpp"

#include <fstream>
#include <nlohmann/json.hpp>

#include "server/config/json_fields.hpp"
#include "shared/core/error.hpp"

namespace leadtime::server {
namespace {

using nlohmann::json;

template <typename T, typename U>
void assign(T& out, const std::optional<U>& v) {
  if (v) out = static_cast<T>(*v);
}

void assign_ms(std::chrono::milliseconds& out, const std::optional<long long>& v) {
  if (v) out = std::chrono::milliseconds(*v);
}

}  // namespace

ServerConfig default_config() {
  ServerConfig c;
  c.web_root = LEADTIME_WEB_ROOT;
  c.migrations_dir = LEADTIME_MIGRATIONS_DIR;
  c.protocols_dir = LEADTIME_PROTOCOLS_DIR;
  return c;
}

std::filesystem::path exports_folder(const ServerConfig& config) {
  if (!config.exports_dir.empty()) return config.exports_dir;
  return config.db_path.parent_path() / "exports";
}

ServerConfig load_config_file(const std::filesystem::path& path, ServerConfig base) {
  const std::string where = "config '" + path.string() + "': ";
  std::ifstream in(path);
  if (!in) throw Error(where + "cannot read the file");
  json root;
  try {
    root = json::parse(in);
  } catch (const json::exception& e) {
    throw Error(where + "not valid JSON: " + e.what());
  }
  if (!root.is_object()) throw Error(where + "the top level must be a JSON object");

  JsonFields f(root, where);
  assign(base.http_address, f.text("http_address", 255));
  assign(base.http_port, f.integer("http_port", 0, 65535));
  assign(base.db_path, f.text("db_path"));
  if (const auto agent = f.text("agent", 255)) base.agent = parse_endpoint(*agent, where + "field 'agent'");
  assign(base.web_root, f.text("web_root"));
  assign(base.migrations_dir, f.text("migrations_dir"));
  assign(base.protocols_dir, f.text("protocols_dir"));
  if (const auto dir = f.text("exports_dir")) {
    if (dir->empty()) f.fail("exports_dir", "must not be empty (leave it out for exports/ beside the database)");
    base.exports_dir = *dir;
  }
  assign(base.command_rate_hz, f.number("command_rate_hz", 1.0, 200.0));
  assign(base.stream_rate_hz, f.number("stream_rate_hz", 1.0, 240.0));
  assign(base.time_sync_rate_hz, f.number("time_sync_rate_hz", 0.2, 50.0));
  if (const auto s = f.number("odometry_filter_s", 0.0, 10.0)) base.odometry_filter = std::chrono::duration<double>(*s);
  if (const auto s = f.number("laser_filter_s", 0.0, 60.0)) base.laser_filter = std::chrono::duration<double>(*s);
  assign(base.key_file, f.text("key_file"));
  assign(base.experimenter_token_file, f.text("experimenter_token_file"));
  if (const json* open = f.any("open_practice")) {
    if (!open->is_boolean()) f.fail("open_practice", "must be true or false");
    base.open_practice = open->get<bool>();
  }
  if (const json* delay = f.any("virtual_delay_ms")) {
    // A number of milliseconds, or "adaptive".
    if (delay->is_string() && delay->get<std::string>() == "adaptive") {
      base.adaptive_virtual_delay = true;
    } else if (delay->is_number_integer() && delay->get<long long>() >= 0 && delay->get<long long>() <= 2000) {
      base.virtual_delay = std::chrono::milliseconds(delay->get<long long>());
      base.adaptive_virtual_delay = false;
    } else {
      f.fail("virtual_delay_ms", "must be a whole number from 0 to 2000, or \"adaptive\"");
    }
  }
  assign_ms(base.virtual_delay_margin, f.integer("virtual_delay_margin_ms", 0, 1000));
  assign_ms(base.link_timeout, f.integer("link_timeout_ms", 50, 60000));
  assign_ms(base.input_timeout, f.integer("input_timeout_ms", 50, 60000));
  if (const json* emulation = f.any("link_emulation")) {
    // One profile (a spec string or an object) for what the server sends, or
    // {"to_agent": …, "from_agent": …} for either direction.
    const bool per_direction = emulation->is_object() && (emulation->contains("to_agent") || emulation->contains("from_agent"));
    if (per_direction) {
      JsonFields e(*emulation, where + "link_emulation: ");
      if (const json* to = e.any("to_agent")) {
        base.emulate_to_agent = link::LinkProfile::from_json(*to, where + "link_emulation.to_agent: ");
      }
      if (const json* from = e.any("from_agent")) {
        base.emulate_from_agent = link::LinkProfile::from_json(*from, where + "link_emulation.from_agent: ");
      }
      e.finish();
    } else {
      base.emulate_to_agent = link::LinkProfile::from_json(*emulation, where + "link_emulation: ");
    }
  }
  if (const json* robot = f.object("robot")) {
    JsonFields r(*robot, where + "robot: ");
    assign(base.robot.max_speed_mps, r.number("max_speed_mps", 0.05, 10.0));
    assign(base.robot.max_accel_mps2, r.number("max_accel_mps2", 0.05, 20.0));
    assign(base.robot.brake_decel_mps2, r.number("brake_decel_mps2", 0.05, 20.0));
    assign(base.robot.max_turn_rate_radps, r.number("max_turn_rate_radps", 0.05, 20.0));
    assign(base.robot.max_turn_accel_radps2, r.number("max_turn_accel_radps2", 0.05, 100.0));
    assign(base.robot.max_curvature_per_m, r.number("max_curvature_per_m", 0.01, 100.0));
    assign(base.robot.radius_m, r.number("radius_m", 0.0, 5.0));
    r.finish();
  }
  assign(base.map_path, f.text("map"));
  if (const json* h = f.object("haptics")) {
    JsonFields k(*h, where + "haptics: ");
    HapticsConfig& c = base.haptics;
    assign(c.rate_hz, k.number("rate_hz", 500.0, 4000.0));
    assign(c.realtime_priority, k.integer("realtime_priority", 0, 99));
    assign(c.mapping.speed_scale_m_per_mps, k.number("speed_scale_m_per_mps", 1e-3, 1.0));
    assign(c.mapping.curvature_scale_m_per_inv_m, k.number("curvature_scale_m_per_inv_m", 1e-4, 1.0));
    assign(c.forces.spring_x_n_per_m, k.number("spring_x_n_per_m", 0.0, 5000.0));
    assign(c.forces.spring_y_n_per_m, k.number("spring_y_n_per_m", 0.0, 5000.0));
    assign(c.forces.damping_n_s_per_m, k.number("damping_n_s_per_m", 0.0, 200.0));
    assign(c.forces.zero_pull_n_per_m, k.number("zero_pull_n_per_m", 0.0, 1000.0));
    assign(c.forces.turn_rate_scale_m_per_radps, k.number("turn_rate_scale_m_per_radps", 1e-4, 1.0));
    assign(c.forces.rotate_entry_speed_mps, k.number("rotate_entry_speed_mps", 0.0, 1.0));
    assign(c.coupling.stiffness_n_per_m, k.number("coupling_stiffness_n_per_m", 1.0, 20000.0));
    assign(c.coupling.damping_n_s_per_m, k.number("coupling_damping_n_s_per_m", 0.0, 500.0));
    assign(c.handle_mass_kg, k.number("handle_mass_kg", 0.005, 10.0));
    assign_ms(c.device_timeout, k.integer("device_timeout_ms", 2, 1000));
    assign(c.obstacle_gain_n_m2, k.number("obstacle_gain_n_m2", 0.0, 1.0));
    assign(c.speed_samples, k.integer("speed_samples", 2, 64));
    assign(c.curvature_samples, k.integer("curvature_samples", 2, 64));
    k.finish();
  }
  if (const json* c = f.object("catching")) {
    JsonFields k(*c, where + "catching: ");
    if (const json* informed = k.any("informed")) {
      if (!informed->is_boolean()) k.fail("informed", "must be true or false");
      base.catching.informed = informed->get<bool>();
    }
    k.finish();
  }
  if (const json* c = f.object("consoles")) {
    JsonFields k(*c, where + "consoles: ");
    ConsolesConfig& s = base.consoles;
    assign(s.operators_per_session, k.integer("operators_per_session", 1, 256));
    assign(s.observers_per_session, k.integer("observers_per_session", 0, 1024));
    assign(s.observers_per_address, k.integer("observers_per_address", 0, 1024));
    assign_ms(s.slow_observer_timeout, k.integer("slow_observer_timeout_ms", 100, 60000));
    k.finish();
  }
  f.finish();
  if (base.http_address.empty()) throw Error(where + "field 'http_address' must not be empty");
  return base;
}

}  // namespace leadtime::server
