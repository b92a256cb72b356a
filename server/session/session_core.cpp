#include "server/session/session_core.hpp"

#include "server/session/catching_room.hpp"
#include "server/session/driving_room.hpp"

namespace leadtime::server {

using std::chrono::nanoseconds;

namespace {

CatchingParams catching_params(const ServerConfig& config) {
  CatchingParams p;
  // An arm target times out as a drive input does.
  p.input_timeout = config.input_timeout;
  p.informed = config.catching.informed;
  return p;
}

std::unique_ptr<Room> make_room(std::uint32_t session_id, const ServerConfig& config, storage::RecordSink& records,
                                haptics::HapticChannels& haptics, nanoseconds start,
                                const std::optional<models::ArmPlacement>& arm) {
  if (arm) {
    return std::make_unique<CatchingRoom>(session_id, *arm, catching_params(config), records, start,
                                          config.virtual_delay);
  }
  return std::make_unique<DrivingRoom>(session_id, config, records, haptics, start);
}

Admission ended() {
  return Admission::refused(Refused::session_ended, "the session has ended; input ignored");
}

}  // namespace

SessionCore::SessionCore(std::uint32_t session_id, const ServerConfig& config, const wire::LinkKey& key,
                         storage::RecordSink& records, haptics::HapticChannels& haptics, nanoseconds start,
                         const std::optional<models::ArmPlacement>& arm)
    : session_id_(session_id),
      records_(records),
      haptics_(haptics),
      link_(session_id, config, key, records, start),
      room_(make_room(session_id, config, records, haptics, start, arm)) {}

SessionCore::~SessionCore() = default;

Admission SessionCore::on_input(nanoseconds now, const OperatorInput& input) {
  if (stopped_) return ended();
  return room_->on_drive_input(now, input);
}

Admission SessionCore::on_arm_target(nanoseconds now, const ArmTargetInput& input) {
  if (stopped_) return ended();
  return room_->on_arm_target(now, input);
}

ThrowAdmission SessionCore::request_throw(nanoseconds now) {
  if (stopped_) {
    return ThrowAdmission::refused(Refused::session_ended, "session " + std::to_string(session_id_) + " has ended");
  }
  return room_->request_throw(now);
}

void SessionCore::record_haptic_samples() {
  const auto vec = [](const bridge_wire::Vec3& v) { return storage::HapticSampleRecord::Vec{v.x, v.y, v.z}; };
  haptics::HapticSample h;
  while (haptics_.samples.try_pop(h)) {
    storage::HapticSampleRecord r;
    r.session_id = session_id_;
    r.at = h.time;
    r.device_sequence = h.device_sequence;
    r.device_position_m = vec(h.device_position_m);
    r.device_velocity_mps = vec(h.device_velocity_mps);
    r.buttons = h.buttons;
    r.engaged = h.engaged;
    r.rotate_mode = h.rotate_mode;
    r.handle_position_m = vec(h.handle_position_m);
    r.environment_force_n = vec(h.environment_force_n);
    r.coupling_force_n = vec(h.coupling_force_n);
    r.obstacle_fx_n = h.obstacle_fx_n;
    r.obstacle_fy_n = h.obstacle_fy_n;
    r.collision_points = h.collision_points;
    r.spin = h.command.mode == drive::Command::Mode::spin;
    r.speed_mps = h.command.speed_mps;
    r.curvature_per_m = h.command.curvature_per_m;
    r.turn_rate_radps = h.command.turn_rate_radps;
    records_.record(std::move(r));
  }
}

void SessionCore::advance(nanoseconds now) {
  if (stopped_) return;
  haptics::HandleCommand h;
  if (haptics_.command.take(h)) room_->on_handle(now, h);
  record_haptic_samples();
  link_.advance(now);
  room_->advance(now, link_);
  link_.check_up(now);
}

void SessionCore::stop(nanoseconds now) {
  if (stopped_) return;
  stopped_ = true;
  room_->stop(now, link_);
  record_event(now, "session_ended", "");
}

void SessionCore::on_datagram(nanoseconds now, std::span<const std::byte> bytes) {
  if (stopped_) return;
  const Arrival a = link_.receive(now, bytes);
  if (a.agent_fresh) room_->on_agent_restart(now);
  if (!a.for_room) return;
  const wire::Payload& p = a.datagram.payload;
  if (const auto* o = std::get_if<wire::Odometry>(&p)) simulated_.odometry = (o->flags & wire::odometry_simulated) != 0;
  if (const auto* arm = std::get_if<wire::ArmState>(&p)) simulated_.arm = (arm->flags & wire::arm_simulated) != 0;
  if (const auto* b = std::get_if<wire::BallEstimateMessage>(&p))
    simulated_.ball = (b->flags & wire::ball_simulated) != 0;
  room_->on_report(now, a.datagram, link_);
}

void SessionCore::record_event(nanoseconds now, const std::string& kind, const std::string& detail) {
  records_.record(storage::EventRecord{session_id_, now, kind, detail});
}

SessionSnapshot SessionCore::snapshot(nanoseconds now) const {
  SessionSnapshot s;
  s.now = now;
  link_.fill(now, s);
  room_->fill(now, s);
  return s;
}

}  // namespace leadtime::server
