#pragma once

// leadtime-agent's network shell: a UDP socket and a 1 kHz timer around the
// AgentCore and the robot it runs, with optional emulation of the link on
// what it sends.

#include <array>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/udp.hpp>
#include <memory>
#include <optional>
#include <span>

#include "robot_agent/agent_core.hpp"
#include "shared/core/clock.hpp"
#include "shared/core/endpoint.hpp"
#include "shared/core/periodic_timer.hpp"
#include "shared/link/emulated_path.hpp"
#include "shared/protocol/link_key.hpp"

namespace leadtime::agent {

struct Options {
  Endpoint listen{"127.0.0.1", 7100};
  AgentCoreOptions core;
  std::optional<link::LinkProfile> emulate_outgoing;  // agent → server
};

class Agent {
 public:
  static constexpr double tick_rate_hz = 1000.0;

  // Binds the socket; throws leadtime::Error naming the address if it cannot.
  // `robot` must outlive the agent; it is called from the io_context's thread.
  Agent(boost::asio::io_context& ioc, const Options& options, RobotInterface& robot, const wire::LinkKey& key,
        const Clock& clock);

  void start();
  [[nodiscard]] boost::asio::ip::udp::endpoint local_endpoint() const;
  [[nodiscard]] const AgentCore& core() const noexcept { return core_; }

 private:
  void do_receive();
  void on_receive(const boost::system::error_code& ec, std::size_t bytes);
  void on_tick();
  void flush_outbox();
  void log_warnings(std::chrono::nanoseconds now);
  void transmit(std::span<const std::byte> bytes);

  const Clock& clock_;
  boost::asio::ip::udp::socket socket_;
  PeriodicTimer timer_;
  AgentCore core_;
  link::EmulatedPath outgoing_;  // what it sends, emulated when asked
  std::array<std::byte, wire::max_datagram_size + 1> rx_{};  // +1 detects oversize
  boost::asio::ip::udp::endpoint sender_;
  // Refusals are logged at most this often, with their reasons, when there were any.
  static constexpr std::chrono::seconds warning_log_period{10};
  std::chrono::nanoseconds next_warning_log_{0};
  std::uint64_t refused_logged_ = 0;
  std::uint64_t stalls_logged_ = 0;
};

}  // namespace leadtime::agent
