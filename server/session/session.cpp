#include "server/session/session.hpp"

#include <boost/asio/ip/address.hpp>
#include <optional>

#include "server/http/json_text.hpp"
#include "server/session/haptic_params.hpp"
#include "shared/core/error.hpp"
#include "shared/core/random_token.hpp"

namespace leadtime::server {

namespace asio = boost::asio;
using asio::ip::udp;
using nlohmann::json;

namespace {

// A room with an arm makes a catching session.
std::optional<models::ArmPlacement> arm_of(const SiteWorld* world) {
  if (world == nullptr || !world->map().arm) return std::nullopt;
  return models::place_arm(*world->map().arm);
}

}  // namespace

Session::Session(asio::io_context& ioc, SessionInfo info, const ServerConfig& config, const Clock& clock,
                 const wire::LinkKey& key, storage::Recorder& recorder, const SiteWorld* world)
    : info_(std::move(info)),
      config_(config),
      clock_(clock),
      world_(world),
      core_(static_cast<std::uint32_t>(info_.id), config_, key, recorder, *channels_, clock.now(), arm_of(world)),
      provenance_(info_.id, config_, info_.agent, recorder),
      haptic_loop_(haptic_loop_params(config_, arm_of(world)), *channels_,
                   world != nullptr ? &world->obstacles() : nullptr, clock.now()),
      haptic_thread_(haptic_loop_, *channels_, clock,
                     haptics::HapticThreadOptions{config_.haptics.rate_hz, config_.haptics.realtime_priority,
                                                  "session " + std::to_string(info_.id) + " haptics"}),
      to_agent_(config_.emulate_to_agent),
      from_agent_(config_.emulate_from_agent),
      socket_(ioc),
      tick_timer_(ioc, tick_rate_hz),
      stream_timer_(ioc, config_.stream_rate_hz),
      consoles_(ConsoleLimits{config_.consoles.operators_per_session, config_.consoles.observers_per_session,
                              config_.consoles.observers_per_address}) {
  boost::system::error_code ec;
  const auto address = asio::ip::make_address(info_.agent.host, ec);
  if (ec) throw Error("agent '" + info_.agent.to_string() + "': " + ec.message());
  const udp::endpoint agent(address, info_.agent.port);
  // A connected socket hears only its agent, and learns of an unreachable one
  // through ICMP errors on receive.
  socket_.open(agent.protocol(), ec);
  if (!ec) socket_.connect(agent, ec);
  if (!ec) socket_.non_blocking(true, ec);
  if (ec) throw Error("agent '" + info_.agent.to_string() + "': cannot open a UDP socket to it: " + ec.message());
}

void Session::start() {
  running_ = true;
  std::string detail = "agent " + info_.agent.to_string() + ", virtual delay " +
                       std::to_string(config_.virtual_delay.count()) + " ms";
  if (config_.emulate_to_agent) detail += ", emulated link to agent: " + config_.emulate_to_agent->to_string();
  if (config_.emulate_from_agent) detail += ", emulated link from agent: " + config_.emulate_from_agent->to_string();
  core_.record_event(clock_.now(), "session_started", detail);
  provenance_.record_start(clock_.now());
  do_receive();
  // The timers live in this object; they call back only while it exists.
  tick_timer_.start([this] { on_tick(); });
  stream_timer_.start([this] { send_frame(); });
}

void Session::stop() {
  if (!running_) return;
  running_ = false;
  const auto now = clock_.now();
  core_.stop(now);
  // The last stop command goes out directly: no emulated link delays an ending.
  core_.drain([this](std::span<const std::byte> b) { transmit(b); });
  tick_timer_.cancel();
  stream_timer_.cancel();
  haptic_thread_.stop();
  bridge_.reset();
  boost::system::error_code ignored;
  socket_.close(ignored);
  consoles_.for_each([](StateSink& sink) { sink.session_ended(); });
  consoles_.clear();
}

Session::~Session() { haptic_thread_.stop(); }

Admission Session::attach_bridge(const BridgeInfo& bridge) {
  if (!running_) return Admission::refused(Refused::session_ended, "the session has ended");
  if (bridge_) return Admission::refused(Refused::busy, "another bridge drives this session");
  bridge_ = bridge;
  haptic_thread_.start();
  ++bridges_attached_;
  core_.record_event(clock_.now(), "bridge_attached",
                     bridge.device + " (" + bridge.name + "), force limit " + std::to_string(bridge.force_limit_n) + " N");
  provenance_.note_input_device(clock_.now(), bridge.device, "bridge");
  return Taken{};
}

void Session::detach_bridge() {
  if (!bridge_) return;
  bridge_.reset();
  forget_ready_if_alone();
  haptics::DeviceInput gone;
  gone.received_at = clock_.now();
  gone.connected = false;
  channels_->device.publish(gone);
  haptic_thread_.stop();
  // The thread has ended (joined): this thread may write its channels now.
  // The handle no longer drives: the room hears so at its next tick.
  haptics::HandleCommand released = channels_->command.latest();
  released.live = false;
  released.time = clock_.now();
  channels_->command.publish(released);
  if (running_) core_.record_event(clock_.now(), "bridge_detached", "");
}

void Session::on_device_frame(const bridge_wire::DeviceFrame& frame) {
  if (!bridge_) return;
  ++device_frames_;
  channels_->device.publish(haptics::DeviceInput{frame, clock_.now(), true});
}

namespace {

Admission ended_input() { return Admission::refused(Refused::session_ended, "the session has ended; input ignored"); }

}  // namespace

Admission Session::apply_input(const OperatorInput& input) {
  if (!running_) return ended_input();
  const auto now = clock_.now();
  provenance_.note_input_device(now, input.source, "console");
  return core_.on_input(now, input);
}

Admission Session::apply_arm_target(const ArmTargetInput& input) {
  if (!running_) return ended_input();
  const auto now = clock_.now();
  provenance_.note_input_device(now, input.source, "console");
  return core_.on_arm_target(now, input);
}

Admission Session::apply_client_info(const ClientInfo& info) {
  if (!running_) return ended_input();
  provenance_.note_client(clock_.now(), info);
  return Taken{};
}

ThrowAdmission Session::request_throw() {
  if (!running_) {
    return ThrowAdmission::refused(Refused::session_ended, "session " + std::to_string(info_.id) + " has ended");
  }
  return core_.request_throw(clock_.now());
}

Admission Session::add_sink(const std::shared_ptr<StateSink>& sink, ConsoleRole role, const std::string& address) {
  // A console may finish its upgrade just after the session ended.
  if (!running_) return Admission::refused(Refused::session_ended, "the session has ended");
  // An operator back after everyone left says "ready" again.
  forget_ready_if_alone();
  if (Admission added = consoles_.add(sink, role, address, info_.id); !added) return added;
  // The scene first, so the console draws the room before the robot in it.
  if (world_ != nullptr) sink->send_frame(world_->scene_frame(), FrameKind::message);
  return Taken{};
}

void Session::forget_ready_if_alone() {
  if (consoles_.operators() == 0 && !bridge_) operator_ready_ = false;
}

OperatorPresence Session::operator_presence() {
  forget_ready_if_alone();
  return {consoles_.operators() + (bridge_ ? 1U : 0U), operator_ready_};
}

Admission Session::mark_operator_ready() {
  if (!running_) return Admission::refused(Refused::session_ended, "the session has ended");
  if (operator_presence().connected == 0) {
    return Admission::refused(Refused::no_operator,
                              "no operator is connected to session " + std::to_string(info_.id) +
                                  ": the subject opens the join link (or a haptic bridge attaches) first");
  }
  if (!operator_ready_) core_.record_event(clock_.now(), "operator_ready", "");
  operator_ready_ = true;
  ++operator_ready_count_;
  return Taken{};
}

const std::string& Session::reissue_join_token() {
  info_.join_token = make_token();
  ++join_generation_;
  core_.record_event(clock_.now(), "join_link_reissued", "");
  consoles_.remove_role(ConsoleRole::operator_console, [](StateSink& sink) {
    sink.access_revoked("the join link was re-issued: ask the experimenter for the new one");
  });
  forget_ready_if_alone();
  return info_.join_token;
}

void Session::do_receive() {
  socket_.async_receive(asio::buffer(rx_), [self = shared_from_this()](const boost::system::error_code& ec,
                                                                        std::size_t n) { self->on_receive(ec, n); });
}

void Session::on_receive(const boost::system::error_code& ec, std::size_t bytes) {
  if (!running_ || ec == asio::error::operation_aborted) return;
  if (ec == asio::error::connection_refused) {
    ++agent_unreachable_;
  } else if (!ec) {
    const auto now = clock_.now();
    from_agent_.pass(now, std::span<const std::byte>(rx_.data(), bytes),
                     [&](std::span<const std::byte> b) { core_.on_datagram(now, b); });
  }
  do_receive();
}

void Session::on_tick() {
  const auto now = clock_.now();
  from_agent_.deliver_due(now, [&](std::span<const std::byte> b) { core_.on_datagram(now, b); });
  core_.advance(now);
  flush_outbox();
  to_agent_.deliver_due(now, [this](std::span<const std::byte> b) { transmit(b); });
}

void Session::flush_outbox() {
  core_.drain([this](std::span<const std::byte> b) {
    to_agent_.pass(clock_.now(), b, [this](std::span<const std::byte> d) { transmit(d); });
  });
}

void Session::transmit(std::span<const std::byte> bytes) {
  boost::system::error_code ec;
  socket_.send(asio::buffer(bytes.data(), bytes.size()), 0, ec);
  if (ec) ++send_failures_;
}

void Session::send_frame() {
  if (consoles_.empty()) return;
  json frame = live_json();
  frame["type"] = "state";
  frame["session_id"] = info_.id;
  frame["seq"] = ++frame_sequence_;
  // One serialization shared by every console.
  const auto text = std::make_shared<const std::string>(json_text(frame));
  consoles_.for_each([&](StateSink& sink) { sink.send_frame(text, FrameKind::state); });
}

std::optional<Session::CatchingStatus> Session::catching_status() const {
  const auto* room = core_.room_as<CatchingRoom>();
  if (room == nullptr) return std::nullopt;
  CatchingStatus s;
  s.at_home = room->arm_at_home();
  s.throws_fired = room->counters().throws_fired;
  s.last_throw = room->last_throw();
  s.assistance = room->assistance();
  return s;
}

void Session::set_informed(bool informed) {
  if (auto* room = core_.room_as<CatchingRoom>()) room->set_informed(informed);
}

void Session::set_assist_system(AssistSystem system) {
  if (auto* room = core_.room_as<CatchingRoom>()) room->set_assist_system(system);
}

void Session::set_automatic_when_idle(bool automatic) {
  if (auto* room = core_.room_as<CatchingRoom>()) room->set_automatic_when_idle(automatic);
}

void Session::keep_poses(bool on) {
  if (auto* room = core_.room_as<DrivingRoom>()) room->keep_poses(on);
}

std::vector<ReportedPose> Session::take_poses() {
  auto* room = core_.room_as<DrivingRoom>();
  return room != nullptr ? room->take_poses() : std::vector<ReportedPose>{};
}

json Session::live_json() {
  json j = snapshot_json(core_.snapshot(clock_.now()), core_.receive_counters(), send_failures_, agent_unreachable_);
  j["haptics"] = haptics_json();
  j["consoles"] = consoles_json();
  const OperatorPresence op = operator_presence();
  j["operator"] = {{"connected", op.connected}, {"ready", op.ready}, {"ready_taken", operator_ready_count_}};
  const SimulatedParts& sim = core_.simulated();
  const auto known = [](const std::optional<bool>& b) { return b ? json(*b) : json(nullptr); };
  j["simulated_robot"] = known(sim.robot());
  j["simulated"] = {{"odometry", known(sim.odometry)}, {"arm", known(sim.arm)}, {"ball", known(sim.ball)}};
  if (!trial_view_.is_null()) j["trial"] = trial_view_;
  return j;
}

json Session::consoles_json() {
  const ConsoleCounts c = consoles_.counts();
  const ConsoleLimits& l = consoles_.limits();
  return {{"operators", c.operators},
          {"observers", c.observers},
          {"limits",
           {{"operators", l.operators},
            {"observers_per_session", l.observers},
            {"observers_per_address", l.observers_per_address},
            {"slow_observer_timeout_ms", config_.consoles.slow_observer_timeout.count()}}},
          {"refused_by_reason",
           {{"operators", c.refused_operators},
            {"observers_per_session", c.refused_observers_per_session},
            {"observers_per_address", c.refused_observers_per_address}}},
          {"closed_slow", c.closed_slow}};
}

json Session::haptics_json() {
  (void)channels_->loop.take(loop_stats_);
  const auto& s = loop_stats_;
  json loop = {{"running", s.running},
               {"realtime", s.realtime},
               {"target_rate_hz", config_.haptics.rate_hz},
               {"rate_hz", s.rate_hz},
               {"cycles", s.cycles},
               {"overruns", s.overruns},
               {"period_us", {{"p50", s.period_p50_us}, {"p99", s.period_p99_us}, {"max", s.period_max_us}}},
               {"cycle_us", {{"p50", s.duration_p50_us}, {"p99", s.duration_p99_us}, {"max", s.duration_max_us}}}};
  const bridge_wire::HandleFrame& h = channels_->handle.latest();
  json bridge = nullptr;
  if (bridge_) {
    bridge = {{"device", bridge_->device},
              {"name", bridge_->name},
              {"force_limit_n", bridge_->force_limit_n},
              {"rate_hz", bridge_->rate_hz},
              {"connected_at", bridge_->connected_at},
              {"device_frames", device_frames_}};
  }
  return {{"loop", loop},
          {"bridge", bridge},
          {"bridges_attached", bridges_attached_},
          {"rotate_mode", (h.flags & bridge_wire::handle_rotate_mode) != 0},
          {"obstacle_forces", obstacle_forces()},
          {"handle_m", {h.position_m.x, h.position_m.y, h.position_m.z}},
          {"environment_force_n", {h.environment_force_n.x, h.environment_force_n.y, h.environment_force_n.z}},
          {"samples_dropped", channels_->samples_dropped.load(std::memory_order_relaxed)}};
}

}  // namespace leadtime::server
