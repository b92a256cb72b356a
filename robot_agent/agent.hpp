#pragma once

// The remote site's program: a simulated differential-drive robot that
// executes time-stamped (v, κ) commands received over UDP and reports its
// odometry to whoever sent the newest valid command.

#include <array>
#include <atomic>
#include <boost/asio/ip/udp.hpp>
#include <chrono>
#include <cstdint>
#include <optional>

#include "robot_agent/command_schedule.hpp"
#include "shared/core/clock.hpp"
#include "shared/core/endpoint.hpp"
#include "shared/core/periodic_timer.hpp"
#include "shared/models/diff_drive.hpp"
#include "shared/protocol/drop_counters.hpp"
#include "shared/protocol/wire.hpp"

namespace leadtime::agent {

struct Options {
  Endpoint listen{"127.0.0.1", 7100};
  double odometry_rate_hz = 20.0;
  double control_rate_hz = 200.0;  // local controller and simulation step
  std::chrono::milliseconds watchdog{500};  // no command for this long: brake to a stop
  std::chrono::milliseconds max_hold{2000};
  drive::Params robot;
};

struct Counters {
  std::atomic<std::uint64_t> commands_received{0};
  std::atomic<std::uint64_t> commands_executed{0};
  std::atomic<std::uint64_t> commands_late{0};
  std::atomic<std::uint64_t> commands_stale{0};
  std::atomic<std::uint64_t> commands_too_far_ahead{0};
  std::atomic<std::uint64_t> commands_queue_full{0};
  std::atomic<std::uint64_t> odometry_sent{0};
  std::atomic<std::uint64_t> watchdog_stops{0};
  std::atomic<std::uint64_t> sessions_seen{0};
  wire::DropCounters dropped;
};

class Agent {
 public:
  // Binds the socket; throws leadtime::Error naming the address if it cannot.
  Agent(boost::asio::io_context& ioc, const Options& options, const Clock& clock);

  void start();
  [[nodiscard]] boost::asio::ip::udp::endpoint local_endpoint() const;
  [[nodiscard]] const Counters& counters() const noexcept { return counters_; }

 private:
  void do_receive();
  void on_receive(const boost::system::error_code& ec, std::size_t bytes);
  void handle_command(const wire::Header& header, const wire::DriveCommand& command);
  void on_control_tick();
  void send_odometry();

  Options options_;
  const Clock& clock_;
  boost::asio::ip::udp::socket socket_;
  PeriodicTimer control_timer_;
  PeriodicTimer odometry_timer_;
  std::chrono::steady_clock::time_point last_control_;

  std::array<std::byte, wire::max_datagram_size + 1> rx_{};  // +1 detects oversize
  std::array<std::byte, wire::max_datagram_size> tx_{};
  boost::asio::ip::udp::endpoint sender_;
  std::optional<boost::asio::ip::udp::endpoint> peer_;
  std::uint32_t peer_session_ = 0;

  CommandSchedule schedule_;
  drive::State state_;
  drive::Command active_;
  std::uint64_t active_sequence_ = 0;
  std::chrono::nanoseconds last_command_time_{0};
  bool stopped_by_watchdog_ = true;
  std::uint64_t odometry_sequence_ = 0;
  Counters counters_;
};

}  // namespace leadtime::agent
