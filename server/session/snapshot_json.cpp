#include <cmath>

#include "server/session/driving_session.hpp"

namespace leadtime::server {

using nlohmann::json;

namespace {

double ms(std::chrono::nanoseconds d) { return std::chrono::duration<double, std::milli>(d).count(); }

json pose_json(double x, double y, double heading) { return {{"x_m", x}, {"y_m", y}, {"heading_rad", heading}}; }

}  // namespace

json snapshot_json(const SessionSnapshot& s, const wire::ReceiveCounters& refused, std::uint64_t send_failures,
                   std::uint64_t agent_unreachable) {
  json dropped = json::object();
  refused.for_each([&](std::string_view name, std::uint64_t n) { dropped[std::string(name)] = n; });
  const auto& l = s.link;
  json link = {
      {"state", s.link_up ? "up" : "down"},
      {"commands_sent", l.commands_sent},
      {"command_send_failures", send_failures},
      {"time_requests_sent", l.time_requests_sent},
      {"datagrams_received", l.datagrams_received},
      {"odometry_received", l.odometry_received},
      {"localizations_received", l.localizations_received},
      {"out_of_order", l.out_of_order},
      {"agent_restarts", l.agent_restarts},
      {"lost", l.lost_estimate},
      {"loss_rate", l.loss_rate},
      {"reorder_rate", l.reorder_rate},
      {"late_command_rate", l.late_command_rate},
      {"watchdog_stop", l.watchdog_stop},
      {"agent_unreachable", agent_unreachable},
      {"datagrams_dropped", dropped},
      {"rtt_ms",
       {{"samples", l.round_trip.samples},
        {"latest", ms(l.round_trip.latest)},
        {"min", ms(l.round_trip.min)},
        {"p50", ms(l.round_trip.p50)},
        {"p95", ms(l.round_trip.p95)},
        {"p99", ms(l.round_trip.p99)},
        {"jitter", ms(l.round_trip.jitter)}}},
      {"clock", {{"synced", l.clock_synced}, {"offset_ms", ms(l.clock_offset)}}},
  };
  link["last_odometry_age_ms"] = s.last_datagram_at.count() > 0 ? json(ms(s.now - s.last_datagram_at)) : json();
  if (!s.link_up) link["reason"] = s.link_down_reason;

  const auto& c = s.prediction.corrected;
  const auto& m = s.measured;
  json frame = {
      {"server_time_ns", s.now.count()},
      {"link", link},
      // What the operator sees: the robot as it will be when today's command arrives.
      {"state_source", "predicted"},
      {"virtual_delay_ms", ms(s.virtual_delay)},
      {"virtual_delay",
       {{"mode", s.adaptive_virtual_delay ? "adaptive" : "fixed"},
        {"ms", ms(s.virtual_delay)},
        {"target_ms", ms(s.virtual_delay_target)},
        {"one_way_p99_ms", ms(s.one_way_p99)}}},
      {"robot",
       {{"x_m", c.x_m},
        {"y_m", c.y_m},
        {"heading_rad", c.heading_rad},
        {"speed_mps", c.speed_mps},
        {"turn_rate_radps", c.turn_rate_radps},
        {"predicted_for_ns", s.prediction.time.count()}}},
      // The newest measurement, as it arrived (delayed): the console's ghost.
      {"measured",
       {{"x_m", m.x_m},
        {"y_m", m.y_m},
        {"heading_rad", m.heading_rad},
        {"speed_mps", m.speed_mps},
        {"turn_rate_radps", m.turn_rate_radps},
        {"measured_at_ns", m.measured_at.count()}}},
      {"command",
       {{"mode", s.command.mode == drive::Command::Mode::spin ? "spin" : "arc"},
        {"speed_mps", s.command.speed_mps},
        {"curvature_per_m", s.command.curvature_per_m},
        {"turn_rate_radps", s.command.turn_rate_radps}}},
      {"input",
       {{"live", s.input_live},
        {"source", s.input_source},
        {"age_ms", s.input_live ? json(ms(s.now - s.last_input_at)) : json()}}},
  };
  if (s.has_ground_truth) {
    const auto& g = s.ground_truth;
    // Reported only by a simulated robot; for evaluation, never for control.
    frame["debug_ground_truth"] = pose_json(g.x_m, g.y_m, g.heading_rad);
    frame["debug_ground_truth"]["measured_at_ns"] = g.measured_at.count();
    // Contacts with the map's things, as the simulated robot counts them.
    frame["debug_ground_truth"]["collisions"] = g.collisions;
    frame["prediction_error"] = {{"rms_m", s.prediction_rms_error_m}, {"samples", s.prediction_error_samples}};
  }
  return frame;
}

}  // namespace leadtime::server
