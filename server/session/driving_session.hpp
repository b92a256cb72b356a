#pragma once

// One driving session's network shell on the server's io_context thread: the
// UDP socket to its robot agent, a 1 kHz tick that runs the SessionCore
// (commands, clock sync, predictor), optional link emulation, and the state
// stream to every console watching.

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
#include "server/session/session_core.hpp"
#include "server/storage/recorder.hpp"
#include "shared/core/clock.hpp"
#include "shared/core/periodic_timer.hpp"
#include "shared/link/link_emulator.hpp"
#include "shared/protocol/link_key.hpp"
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

enum class SinkAdmission : std::uint8_t { added, too_many, session_ended };

class DrivingSession : public std::enable_shared_from_this<DrivingSession> {
 public:
  static constexpr std::size_t sink_limit = 32;  // consoles per session
  static constexpr double tick_rate_hz = 1000.0;

  DrivingSession(boost::asio::io_context& ioc, SessionInfo info, const ServerConfig& config, const Clock& clock,
                 const wire::LinkKey& key, storage::Recorder& recorder);

  void start();
  void stop();

  // False when the session has ended (the input is ignored).
  bool apply_input(const OperatorInput& input);
  [[nodiscard]] SinkAdmission add_sink(const std::shared_ptr<StateSink>& sink);

  [[nodiscard]] const SessionInfo& info() const noexcept { return info_; }
  // Live part of the session object of the API: link, robot, command.
  [[nodiscard]] nlohmann::json live_json() const;

 private:
  void do_receive();
  void on_receive(const boost::system::error_code& ec, std::size_t bytes);
  void on_tick();
  void flush_outbox();
  void transmit(std::span<const std::byte> bytes);
  void send_frame();

  SessionInfo info_;
  const ServerConfig& config_;
  const Clock& clock_;
  SessionCore core_;
  std::unique_ptr<link::LinkEmulator> to_agent_;    // emulated outgoing link
  std::unique_ptr<link::LinkEmulator> from_agent_;  // emulated incoming link

  boost::asio::ip::udp::socket socket_;
  PeriodicTimer tick_timer_;
  PeriodicTimer stream_timer_;
  std::array<std::byte, wire::max_datagram_size + 1> rx_{};  // +1 detects oversize
  bool running_ = false;
  std::uint64_t send_failures_ = 0;
  std::uint64_t agent_unreachable_ = 0;  // ICMP port unreachable seen
  std::uint64_t frame_sequence_ = 0;
  std::vector<std::weak_ptr<StateSink>> sinks_;
};

// The session's state as the API and the stream show it.
[[nodiscard]] nlohmann::json snapshot_json(const SessionSnapshot& s, const wire::ReceiveCounters& refused,
                                           std::uint64_t send_failures, std::uint64_t agent_unreachable);

}  // namespace leadtime::server
