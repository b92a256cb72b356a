#include "robot_agent/agent.hpp"

#include <boost/asio/ip/address.hpp>
#include <cstdio>

#include "shared/core/error.hpp"

namespace leadtime::agent {

namespace asio = boost::asio;
using asio::ip::udp;

Agent::Agent(asio::io_context& ioc, const Options& options, const Clock& clock)
    : options_(options),
      clock_(clock),
      socket_(ioc),
      control_timer_(ioc, options.control_rate_hz),
      odometry_timer_(ioc, options.odometry_rate_hz),
      schedule_(options.max_hold) {
  boost::system::error_code ec;
  const auto address = asio::ip::make_address(options.listen.host, ec);
  if (ec) throw Error("--listen '" + options.listen.to_string() + "': " + ec.message());
  const udp::endpoint endpoint(address, options.listen.port);
  socket_.open(endpoint.protocol(), ec);
  if (!ec) socket_.bind(endpoint, ec);
  if (ec) throw Error("cannot listen on udp " + options.listen.to_string() + ": " + ec.message());
}

udp::endpoint Agent::local_endpoint() const { return socket_.local_endpoint(); }

void Agent::start() {
  last_control_ = std::chrono::steady_clock::now();
  do_receive();
  control_timer_.start([this] { on_control_tick(); });
  odometry_timer_.start([this] { send_odometry(); });
}

void Agent::do_receive() {
  socket_.async_receive_from(asio::buffer(rx_), sender_,
                             [this](const boost::system::error_code& ec, std::size_t n) { on_receive(ec, n); });
}

void Agent::on_receive(const boost::system::error_code& ec, std::size_t bytes) {
  if (ec == asio::error::operation_aborted) return;
  if (!ec) {
    wire::Datagram d;
    const auto err = wire::decode(std::span<const std::byte>(rx_.data(), bytes), d);
    if (err != wire::DecodeError::ok) {
      counters_.dropped.count(err);
    } else if (const auto* command = std::get_if<wire::DriveCommand>(&d.payload)) {
      if (!peer_ || d.header.session_id != peer_session_ || sender_ != *peer_) {
        // Sequence numbers are per session and sender: a new one starts afresh
        // (a restarted server may reuse a session id from a new port).
        schedule_.reset();
        counters_.sessions_seen.fetch_add(1, std::memory_order_relaxed);
        std::fprintf(stderr, "leadtime-agent: now driven by session %u from %s:%u\n", d.header.session_id,
                     sender_.address().to_string().c_str(), static_cast<unsigned>(sender_.port()));
      }
      peer_ = sender_;
      peer_session_ = d.header.session_id;
      handle_command(d.header, *command);
    } else {
      // A well-formed datagram of a kind the agent does not take (odometry).
      counters_.dropped.count(wire::DecodeError::unknown_type);
    }
  }
  // Errors such as ICMP port-unreachable from an earlier send are not fatal.
  do_receive();
}

void Agent::handle_command(const wire::Header& header, const wire::DriveCommand& command) {
  counters_.commands_received.fetch_add(1, std::memory_order_relaxed);
  const auto now = clock_.now();
  const TimedCommand timed{header.sequence, command.exec_time, {command.speed_mps, command.curvature_per_m}};
  switch (schedule_.admit(timed, now)) {
    case Admission::held: break;
    case Admission::late: counters_.commands_late.fetch_add(1, std::memory_order_relaxed); break;
    case Admission::stale: counters_.commands_stale.fetch_add(1, std::memory_order_relaxed); return;
    case Admission::too_far_ahead: counters_.commands_too_far_ahead.fetch_add(1, std::memory_order_relaxed); return;
    case Admission::queue_full: counters_.commands_queue_full.fetch_add(1, std::memory_order_relaxed); return;
  }
  last_command_time_ = now;
}

void Agent::on_control_tick() {
  const auto now = clock_.now();
  if (const auto due = schedule_.take_due(now)) {
    active_ = due->command;
    active_sequence_ = due->sequence;
    counters_.commands_executed.fetch_add(1, std::memory_order_relaxed);
    stopped_by_watchdog_ = false;
  }
  if (!stopped_by_watchdog_ && now - last_command_time_ > options_.watchdog) {
    // Commands stopped arriving: brake to a safe stop until they resume.
    active_ = drive::Command{};
    stopped_by_watchdog_ = true;
    counters_.watchdog_stops.fetch_add(1, std::memory_order_relaxed);
    std::fprintf(stderr, "leadtime-agent: no command for %lld ms, stopping the robot\n",
                 static_cast<long long>(options_.watchdog.count()));
  }
  const auto steady_now = std::chrono::steady_clock::now();
  state_ = drive::step(options_.robot, state_, active_, steady_now - last_control_);
  last_control_ = steady_now;
}

void Agent::send_odometry() {
  if (!peer_) return;
  const auto now = clock_.now();
  wire::Datagram d;
  d.header.type = wire::MessageType::odometry;
  d.header.session_id = peer_session_;
  d.header.sequence = ++odometry_sequence_;
  d.header.send_time = now;
  d.payload = wire::Odometry{now, state_.x_m, state_.y_m, state_.heading_rad, state_.speed_mps,
                             state_.turn_rate_radps, active_sequence_};
  const std::size_t n = wire::encode(d, tx_);
  boost::system::error_code ec;
  socket_.send_to(asio::buffer(tx_.data(), n), *peer_, 0, ec);
  if (!ec) counters_.odometry_sent.fetch_add(1, std::memory_order_relaxed);
}

}  // namespace leadtime::agent
