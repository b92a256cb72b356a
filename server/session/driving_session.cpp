#include "server/session/driving_session.hpp"

#include <algorithm>
#include <boost/asio/ip/address.hpp>
#include <cmath>

#include "server/http/json_text.hpp"
#include "shared/core/error.hpp"

namespace leadtime::server {

namespace asio = boost::asio;
using asio::ip::udp;
using nlohmann::json;

namespace {

double ms_between(std::chrono::nanoseconds from, std::chrono::nanoseconds to) {
  return std::chrono::duration<double, std::milli>(to - from).count();
}

}  // namespace

DrivingSession::DrivingSession(asio::io_context& ioc, SessionInfo info, const ServerConfig& config,
                               const Clock& clock, storage::Recorder& recorder)
    : ioc_(ioc),
      info_(std::move(info)),
      config_(config),
      clock_(clock),
      recorder_(recorder),
      socket_(ioc),
      command_timer_(ioc, config.command_rate_hz),
      stream_timer_(ioc, config.stream_rate_hz) {
  boost::system::error_code ec;
  const auto address = asio::ip::make_address(info_.agent.host, ec);
  if (ec) throw Error("agent '" + info_.agent.to_string() + "': " + ec.message());
  agent_endpoint_ = udp::endpoint(address, info_.agent.port);
  // A connected socket hears only its agent, and learns of an unreachable one
  // through ICMP errors on receive.
  socket_.open(agent_endpoint_.protocol(), ec);
  if (!ec) socket_.connect(agent_endpoint_, ec);
  if (!ec) socket_.non_blocking(true, ec);
  if (ec) throw Error("agent '" + info_.agent.to_string() + "': cannot open a UDP socket to it: " + ec.message());
}

void DrivingSession::start() {
  running_ = true;
  record_event("session_started", "agent " + info_.agent.to_string());
  do_receive();
  // The timers live in this object; they call back only while it exists.
  command_timer_.start([this] { send_command(); });
  stream_timer_.start([this] { send_frame(); });
}

void DrivingSession::stop() {
  if (!running_) return;
  running_ = false;
  // Leave the robot with a stop command rather than the last motion.
  input_ = OperatorInput{};
  send_command();
  command_timer_.cancel();
  stream_timer_.cancel();
  boost::system::error_code ignored;
  socket_.close(ignored);
  for (const auto& weak : sinks_) {
    if (const auto sink = weak.lock()) sink->session_ended();
  }
  sinks_.clear();
  record_event("session_ended", "");
}

bool DrivingSession::apply_input(const OperatorInput& input) {
  if (!running_) return false;
  const auto now = clock_.now();
  input_ = input;
  input_.command.speed_mps =
      std::clamp(input.command.speed_mps, -config_.robot.max_speed_mps, config_.robot.max_speed_mps);
  input_.command.curvature_per_m =
      std::clamp(input.command.curvature_per_m, -config_.robot.max_curvature_per_m, config_.robot.max_curvature_per_m);
  last_input_at_ = now;
  if (input_timed_out_) {
    input_timed_out_ = false;
    record_event("input_live", input.source);
  }
  recorder_.record(storage::InputRecord{info_.id, input.sequence, now, input.client_time_ms,
                                        input_.command.speed_mps, input_.command.curvature_per_m, input.source});
  return true;
}

SinkAdmission DrivingSession::add_sink(const std::shared_ptr<StateSink>& sink) {
  // A console may finish its upgrade just after the session ended.
  if (!running_) return SinkAdmission::session_ended;
  std::erase_if(sinks_, [](const auto& w) { return w.expired(); });
  if (sinks_.size() >= sink_limit) return SinkAdmission::too_many;
  sinks_.push_back(sink);
  return SinkAdmission::added;
}

drive::Command DrivingSession::current_command(std::chrono::nanoseconds now) const noexcept {
  // A console that stopped talking (closed, crashed, lost) must not leave the
  // robot driving.
  if (now - last_input_at_ > config_.input_timeout) return drive::Command{};
  return input_.command;
}

void DrivingSession::do_receive() {
  socket_.async_receive(asio::buffer(rx_), [self = shared_from_this()](const boost::system::error_code& ec,
                                                                        std::size_t n) { self->on_receive(ec, n); });
}

void DrivingSession::on_receive(const boost::system::error_code& ec, std::size_t bytes) {
  if (!running_ || ec == asio::error::operation_aborted) return;
  if (ec == asio::error::connection_refused) {
    ++counters_.agent_unreachable;
  } else if (!ec) {
    wire::Datagram d;
    const auto err = wire::decode(std::span<const std::byte>(rx_.data(), bytes), d);
    if (err != wire::DecodeError::ok) {
      counters_.dropped.count(err);
    } else if (d.header.session_id != static_cast<std::uint32_t>(info_.id)) {
      ++counters_.wrong_session;
    } else if (const auto* odometry = std::get_if<wire::Odometry>(&d.payload)) {
      handle_odometry(d.header, *odometry);
    } else {
      counters_.dropped.count(wire::DecodeError::unknown_type);
    }
  }
  do_receive();
}

void DrivingSession::handle_odometry(const wire::Header& header, const wire::Odometry& odometry) {
  const auto now = clock_.now();
  recorder_.record(storage::OdometryRecord{info_.id, header.sequence, odometry.measured_at, now, odometry.x_m,
                                           odometry.y_m, odometry.heading_rad, odometry.speed_mps,
                                           odometry.turn_rate_radps, odometry.last_command_sequence});
  ++counters_.odometry_received;
  // Newest wins: an older sample arriving late is recorded but not shown.
  if (header.sequence <= newest_odometry_sequence_) {
    if (odometry.measured_at <= robot_.measured_at) {
      ++counters_.odometry_out_of_order;
      return;
    }
    // A lower number measured later: the agent restarted and numbers afresh.
    ++counters_.agent_restarts;
    record_event("agent_restarted", "odometry sequence went back from " + std::to_string(newest_odometry_sequence_) +
                                        " to " + std::to_string(header.sequence));
  }
  newest_odometry_sequence_ = header.sequence;
  robot_ = odometry;
  last_odometry_at_ = now;
  update_link_state(now);
}

void DrivingSession::send_command() {
  const auto now = clock_.now();
  const drive::Command command = current_command(now);
  if (!input_timed_out_ && now - last_input_at_ > config_.input_timeout) {
    input_timed_out_ = true;
    record_event("input_timeout", "no operator input: commanding a stop");
  }
  wire::Datagram d;
  d.header.type = wire::MessageType::drive_command;
  d.header.session_id = static_cast<std::uint32_t>(info_.id);
  d.header.sequence = ++command_sequence_;
  d.header.send_time = now;
  // Clock offset to the agent is taken as zero until time sync measures it.
  const auto exec_time = now + std::chrono::duration_cast<std::chrono::nanoseconds>(config_.virtual_delay);
  d.payload = wire::DriveCommand{exec_time, command.speed_mps, command.curvature_per_m};
  const std::size_t n = wire::encode(d, tx_);
  boost::system::error_code ec;
  socket_.send(asio::buffer(tx_.data(), n), 0, ec);
  if (ec) {
    ++counters_.command_send_failures;
  } else {
    ++counters_.commands_sent;
  }
  last_command_ = command;
  recorder_.record(storage::CommandRecord{info_.id, d.header.sequence, now, exec_time, command.speed_mps,
                                          command.curvature_per_m});
}

void DrivingSession::update_link_state(std::chrono::nanoseconds now) {
  const bool up = counters_.odometry_received > 0 && now - last_odometry_at_ <= config_.link_timeout;
  if (up == link_up_) return;
  link_up_ = up;
  record_event(up ? "link_up" : "link_down",
               up ? "" : "no odometry for " + std::to_string(config_.link_timeout.count()) + " ms");
}

void DrivingSession::send_frame() {
  const auto now = clock_.now();
  update_link_state(now);
  std::erase_if(sinks_, [](const auto& w) { return w.expired(); });
  if (sinks_.empty()) return;
  json frame = live_json();
  frame["type"] = "state";
  frame["session_id"] = info_.id;
  frame["seq"] = ++frame_sequence_;
  frame["server_time_ns"] = now.count();
  // One serialization shared by every console.
  const auto text = std::make_shared<const std::string>(json_text(frame));
  for (const auto& weak : sinks_) {
    if (const auto sink = weak.lock()) sink->send_frame(text);
  }
}

json DrivingSession::link_json(std::chrono::nanoseconds now) const {
  json dropped = json::object();
  counters_.dropped.for_each([&](std::string_view name, std::uint64_t n) { dropped[std::string(name)] = n; });
  json link = {
      {"state", link_up_ ? "up" : "down"},
      {"commands_sent", counters_.commands_sent},
      {"command_send_failures", counters_.command_send_failures},
      {"odometry_received", counters_.odometry_received},
      {"odometry_out_of_order", counters_.odometry_out_of_order},
      {"agent_restarts", counters_.agent_restarts},
      {"wrong_session", counters_.wrong_session},
      {"agent_unreachable", counters_.agent_unreachable},
      {"datagrams_dropped", dropped},
  };
  link["last_odometry_age_ms"] = counters_.odometry_received > 0 ? json(ms_between(last_odometry_at_, now)) : json();
  if (!link_up_) {
    link["reason"] = counters_.odometry_received == 0 ? "no odometry received from the agent yet"
                                                      : "no odometry for over " +
                                                            std::to_string(config_.link_timeout.count()) + " ms";
  }
  return link;
}

json DrivingSession::live_json() const {
  const auto now = clock_.now();
  return {
      {"link", link_json(now)},
      // Until the predictor exists the robot shown is the last measured one.
      {"state_source", "measured"},
      {"robot",
       {{"x_m", robot_.x_m},
        {"y_m", robot_.y_m},
        {"heading_rad", robot_.heading_rad},
        {"speed_mps", robot_.speed_mps},
        {"turn_rate_radps", robot_.turn_rate_radps},
        {"measured_at_ns", robot_.measured_at.count()}}},
      {"command", {{"speed_mps", last_command_.speed_mps}, {"curvature_per_m", last_command_.curvature_per_m}}},
      {"input",
       {{"live", !input_timed_out_},
        {"source", input_.source},
        {"age_ms", last_input_at_.count() > 0 ? json(ms_between(last_input_at_, now)) : json()}}},
  };
}

void DrivingSession::record_event(const std::string& kind, const std::string& detail) {
  recorder_.record(storage::EventRecord{info_.id, clock_.now(), kind, detail});
}

}  // namespace leadtime::server
