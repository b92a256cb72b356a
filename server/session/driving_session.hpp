#pragma once

// One driving session: the UDP link to its robot agent, the command stream
// sent at the robot's rate, the odometry coming back, and the state stream to
// every console watching. Lives on the server's io_context thread.

#include <array>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/udp.hpp>
#include <chrono>
#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "server/config/server_config.hpp"
#include "server/storage/recorder.hpp"
#include "shared/core/clock.hpp"
#include "shared/core/periodic_timer.hpp"
#include "shared/models/diff_drive.hpp"
#include "shared/protocol/drop_counters.hpp"
#include "shared/protocol/wire.hpp"

namespace leadtime::server {

// Receives the state frames of a session (a console's WebSocket).
class StateSink {
 public:
  virtual ~StateSink() = default;
  virtual void send_frame(std::shared_ptr<const std::string> frame) = 0;
  virtual void session_ended() = 0;
};

struct SessionInfo {
  std::int64_t id = 0;
  std::string name;
  Endpoint agent;
  std::string created_at;
};

// One operator input, already validated at the WebSocket boundary.
struct OperatorInput {
  std::int64_t sequence = 0;
  double client_time_ms = 0.0;
  drive::Command command;
  std::string source;
};

struct LinkCounters {
  std::uint64_t commands_sent = 0;
  std::uint64_t command_send_failures = 0;
  std::uint64_t odometry_received = 0;
  std::uint64_t odometry_out_of_order = 0;
  std::uint64_t agent_restarts = 0;
  std::uint64_t wrong_session = 0;
  std::uint64_t agent_unreachable = 0;  // ICMP port unreachable seen
  wire::DropCounters dropped;
};

enum class SinkAdmission : std::uint8_t { added, too_many, session_ended };

class DrivingSession : public std::enable_shared_from_this<DrivingSession> {
 public:
  static constexpr std::size_t sink_limit = 32;  // consoles per session

  DrivingSession(boost::asio::io_context& ioc, SessionInfo info, const ServerConfig& config, const Clock& clock,
                 storage::Recorder& recorder);

  void start();
  void stop();

  // False when the session has ended (the input is ignored).
  bool apply_input(const OperatorInput& input);
  [[nodiscard]] SinkAdmission add_sink(const std::shared_ptr<StateSink>& sink);

  [[nodiscard]] const SessionInfo& info() const noexcept { return info_; }
  [[nodiscard]] bool link_up() const noexcept { return link_up_; }
  // Live part of the session object of the API: link, robot, command.
  [[nodiscard]] nlohmann::json live_json() const;

 private:
  void do_receive();
  void on_receive(const boost::system::error_code& ec, std::size_t bytes);
  void handle_odometry(const wire::Header& header, const wire::Odometry& odometry);
  void send_command();
  void send_frame();
  void update_link_state(std::chrono::nanoseconds now);
  void record_event(const std::string& kind, const std::string& detail);
  [[nodiscard]] nlohmann::json link_json(std::chrono::nanoseconds now) const;
  [[nodiscard]] drive::Command current_command(std::chrono::nanoseconds now) const noexcept;

  boost::asio::io_context& ioc_;
  SessionInfo info_;
  const ServerConfig& config_;
  const Clock& clock_;
  storage::Recorder& recorder_;

  boost::asio::ip::udp::socket socket_;
  boost::asio::ip::udp::endpoint agent_endpoint_;
  PeriodicTimer command_timer_;
  PeriodicTimer stream_timer_;
  std::array<std::byte, wire::max_datagram_size + 1> rx_{};  // +1 detects oversize
  std::array<std::byte, wire::max_datagram_size> tx_{};
  bool running_ = false;

  std::uint64_t command_sequence_ = 0;
  std::uint64_t newest_odometry_sequence_ = 0;
  std::uint64_t frame_sequence_ = 0;
  OperatorInput input_;
  std::chrono::nanoseconds last_input_at_{0};
  bool input_timed_out_ = true;
  drive::Command last_command_;
  wire::Odometry robot_;
  std::chrono::nanoseconds last_odometry_at_{0};  // server clock
  bool link_up_ = false;
  LinkCounters counters_;
  std::vector<std::weak_ptr<StateSink>> sinks_;
};

}  // namespace leadtime::server
