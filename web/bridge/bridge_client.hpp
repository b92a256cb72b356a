#pragma once

// The bridge's network end: a Beast WebSocket client to
// ws://HOST:PORT/ws/sessions/{id}/haptics, run on its own thread (run()).
// It talks to the device loop only through lock-free hand-overs:
//   device frames  device loop → here: SpscRing (drained every pump period;
//                  while a write is in flight only the newest frame is kept)
//   handle frames  here → device loop: LatestValue, stamped on arrival
//   connected      an atomic flag, true from the welcome until the session fails
// When the server goes away it reconnects with backoff (100 ms doubling to
// 2 s); the device loop renders zero force meanwhile.

#include <atomic>
#include <boost/asio/io_context.hpp>
#include <boost/asio/steady_timer.hpp>
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>

#include "web/bridge/bridge_core.hpp"
#include "shared/concurrency/latest_value.hpp"
#include "shared/concurrency/spsc_ring.hpp"
#include "shared/core/clock.hpp"
#include "shared/core/endpoint.hpp"
#include "shared/protocol/bridge_wire.hpp"

namespace leadtime::bridge {

inline constexpr std::size_t device_queue_limit = 64;  // device frames between the loop and the network thread
using DeviceFrameRing = concurrency::SpscRing<bridge_wire::DeviceFrame, device_queue_limit>;
using HandleMailbox = concurrency::LatestValue<ReceivedHandle>;

struct ClientConfig {
  Endpoint server{"127.0.0.1", 8080};
  std::uint64_t session_id = 0;
  std::string join_token;  // the session's (docs/access.md); empty in an open practice room
  std::string hello;  // make_hello(...)
  std::chrono::milliseconds connect_timeout{3000};  // TCP connect, WebSocket upgrade, and the welcome
  std::chrono::milliseconds idle_timeout{2000};     // no byte from the server this long: reconnect
  std::chrono::milliseconds backoff_min{100};
  std::chrono::milliseconds backoff_max{2000};
  std::chrono::microseconds pump_period{250};  // how often queued device frames are sent
};

// Written by the network thread, read by anyone.
struct ClientStatus {
  std::atomic<bool> connected{false};
  std::atomic<std::uint64_t> attempts{0};
  std::atomic<std::uint64_t> sessions{0};  // welcomes received
  std::atomic<std::uint64_t> frames_sent{0};
  std::atomic<std::uint64_t> frames_received{0};
  std::atomic<std::uint64_t> frames_dropped{0};  // device frames replaced by a newer one while a write was in flight
  std::atomic<std::uint64_t> bad_frames{0};      // binary messages that did not decode as handle frames
  std::atomic<std::uint64_t> server_errors{0};   // {"type":"error"} texts
};

class BridgeClient {
 public:
  // `clock` stamps arriving handle frames: it must be the device loop's clock.
  BridgeClient(ClientConfig config, const Clock& clock, DeviceFrameRing& outgoing, HandleMailbox& incoming,
               ClientStatus& status);
  ~BridgeClient();
  BridgeClient(const BridgeClient&) = delete;
  BridgeClient& operator=(const BridgeClient&) = delete;

  // Connects and keeps connecting until stop(); returns after stop().
  void run();
  // From any thread: close the session and make run() return.
  void stop();

  // The socket's path, as printed (without the join token).
  [[nodiscard]] std::string target() const;

 private:
  class Connection;
  friend class Connection;

  void connect();
  void on_session_lost(const Connection* which, const std::string& why);
  void pump();
  void publish(const bridge_wire::HandleFrame& frame) noexcept;

  ClientConfig config_;
  const Clock& clock_;
  DeviceFrameRing& outgoing_;
  HandleMailbox& incoming_;
  ClientStatus& status_;
  boost::asio::io_context ioc_{1};
  boost::asio::steady_timer reconnect_timer_;
  boost::asio::steady_timer pump_timer_;
  std::shared_ptr<Connection> connection_;
  std::chrono::milliseconds backoff_;
  std::chrono::steady_clock::time_point pump_next_{};
  std::string last_failure_;
  std::uint64_t handles_received_ = 0;
  bool stopping_ = false;
};

}  // namespace leadtime::bridge
