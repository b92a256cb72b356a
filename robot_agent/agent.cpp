#include "robot_agent/agent.hpp"

#include <boost/asio/ip/address.hpp>

#include "shared/core/error.hpp"

namespace leadtime::agent {

namespace asio = boost::asio;
using asio::ip::udp;

Agent::Agent(asio::io_context& ioc, const Options& options, RobotInterface& robot, const wire::LinkKey& key,
             const Clock& clock)
    : clock_(clock),
      socket_(ioc),
      timer_(ioc, tick_rate_hz),
      core_(options.core, robot, key, clock.now()),
      outgoing_(options.emulate_outgoing) {
  boost::system::error_code ec;
  const auto address = asio::ip::make_address(options.listen.host, ec);
  if (ec) throw Error("--listen '" + options.listen.to_string() + "': " + ec.message());
  const udp::endpoint endpoint(address, options.listen.port);
  socket_.open(endpoint.protocol(), ec);
  if (!ec) socket_.bind(endpoint, ec);
  if (!ec) socket_.non_blocking(true, ec);
  if (ec) throw Error("cannot listen on udp " + options.listen.to_string() + ": " + ec.message());
}

udp::endpoint Agent::local_endpoint() const { return socket_.local_endpoint(); }

void Agent::start() {
  do_receive();
  timer_.start([this] { on_tick(); });
}

void Agent::do_receive() {
  socket_.async_receive_from(asio::buffer(rx_), sender_,
                             [this](const boost::system::error_code& ec, std::size_t n) { on_receive(ec, n); });
}

void Agent::on_receive(const boost::system::error_code& ec, std::size_t bytes) {
  if (ec == asio::error::operation_aborted) return;
  // Other errors (an ICMP port-unreachable from an earlier send) are not fatal.
  if (!ec && core_.on_datagram(clock_.now(), std::span<const std::byte>(rx_.data(), bytes))) {
    // Reports go to whoever sent the newest authentic datagram.
    peer_ = sender_;
    flush_outbox();
  }
  do_receive();
}

void Agent::on_tick() {
  const auto now = clock_.now();
  core_.advance(now);
  flush_outbox();
  outgoing_.deliver_due(now, [this](std::span<const std::byte> b) { transmit(b); });
}

void Agent::flush_outbox() {
  core_.drain([this](std::span<const std::byte> b) {
    outgoing_.pass(clock_.now(), b, [this](std::span<const std::byte> d) { transmit(d); });
  });
}

void Agent::transmit(std::span<const std::byte> bytes) {
  if (!peer_) return;
  boost::system::error_code ec;
  socket_.send_to(asio::buffer(bytes.data(), bytes.size()), *peer_, 0, ec);
}

}  // namespace leadtime::agent
