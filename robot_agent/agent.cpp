#include "robot_agent/agent.hpp"

#include <boost/asio/ip/address.hpp>
#include <spdlog/spdlog.h>
#include <string>

#include "shared/core/error.hpp"

namespace leadtime::agent {

namespace asio = boost::asio;
using asio::ip::udp;

namespace {

wire::PeerAddress peer_of(const udp::endpoint& e) {
  wire::PeerAddress p;
  const auto v6 =
      e.address().is_v4() ? asio::ip::make_address_v6(asio::ip::v4_mapped, e.address().to_v4()) : e.address().to_v6();
  p.address = v6.to_bytes();
  p.port = e.port();
  return p;
}

udp::endpoint endpoint_of(const wire::PeerAddress& p) {
  const asio::ip::address_v6 v6(p.address);
  if (v6.is_v4_mapped()) return {asio::ip::make_address_v4(asio::ip::v4_mapped, v6), p.port};
  return {v6, p.port};
}

}  // namespace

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
  if (!ec && core_.on_datagram(clock_.now(), std::span<const std::byte>(rx_.data(), bytes), peer_of(sender_))) {
    // A hello's welcome goes back to whoever sent it, at once; it carries nothing of the robot's.
    const auto reply = core_.reply();
    if (!reply.empty()) {
      boost::system::error_code ignored;
      socket_.send_to(asio::buffer(reply.data(), reply.size()), sender_, 0, ignored);
    }
    flush_outbox();
  }
  do_receive();
}

void Agent::on_tick() {
  const auto now = clock_.now();
  if (now >= next_warning_log_) log_warnings(now);
  core_.advance(now);
  flush_outbox();
  outgoing_.deliver_due(now, [this](std::span<const std::byte> b) { transmit(b); });
}

void Agent::log_warnings(std::chrono::nanoseconds now) {
  next_warning_log_ = now + warning_log_period;
  const auto& c = core_.counters();
  if (const std::uint64_t stalls = c.stalls.load(); stalls != stalls_logged_) {
    spdlog::warn(
        "ran {} times 20 ms or more behind in the last {} s (longest so far {:.0f} ms): a stall (the machine is "
        "too busy for this agent) or a step of the clock; a simulated catching site loses the camera frames of it",
        stalls - stalls_logged_, warning_log_period.count(), 1e-6 * static_cast<double>(c.longest_stall_ns.load()));
    stalls_logged_ = stalls;
  }
  const auto& r = core_.receive_counters();
  if (r.refused() == refused_logged_) return;
  std::string reasons;
  r.for_each([&](std::string_view name, std::uint64_t n) {
    if (n > 0) reasons += " " + std::string(name) + " " + std::to_string(n) + ",";
  });
  reasons.pop_back();
  spdlog::warn("refused {} datagrams in the last {} s (all so far:{})", r.refused() - refused_logged_,
               warning_log_period.count(), reasons);
  refused_logged_ = r.refused();
}

void Agent::flush_outbox() {
  core_.drain([this](std::span<const std::byte> b) {
    outgoing_.pass(clock_.now(), b, [this](std::span<const std::byte> d) { transmit(d); });
  });
}

void Agent::transmit(std::span<const std::byte> bytes) {
  // Reports go only to the server the handshake was made with.
  const wire::PeerAddress* peer = core_.peer();
  if (peer == nullptr) return;
  boost::system::error_code ec;
  socket_.send_to(asio::buffer(bytes.data(), bytes.size()), endpoint_of(*peer), 0, ec);
}

}  // namespace leadtime::agent
