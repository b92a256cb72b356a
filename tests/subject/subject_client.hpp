#pragma once

// leadtime-subject's network end: a Beast WebSocket client that joins a
// session's console socket, ws://HOST:PORT/ws/sessions/{id}?token=…, as an
// operator, reads its frames into the synthetic subject
// (tests/subject/subject_model.hpp) and sends the subject's arm targets at
// the configured rate with source "synthetic". One thread (run()); all
// handlers run on it. A frame that fails its check is reported by field and
// skipped. Ends when the session ends (the server closes the socket), after
// the throws asked for, or on stop().

#include <boost/asio/io_context.hpp>
#include <boost/asio/steady_timer.hpp>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "tests/subject/subject_model.hpp"
#include "shared/core/endpoint.hpp"

namespace leadtime::subject {

struct ClientConfig {
  Endpoint server{"127.0.0.1", 8080};
  std::uint64_t session_id = 0;
  std::string join_token;
  intent::Skill skill = intent::Skill::intermediate;
  std::uint64_t seed = 1;
  double rate_hz = 100.0;
  std::uint32_t throws = 0;  // stop after this many finished throws; 0: until the session ends
  std::FILE* log = nullptr;  // JSON lines of every target sent; null: none
  std::chrono::milliseconds connect_timeout{3000};
};

struct ClientSummary {
  std::uint64_t frames = 0;
  std::uint64_t bad_frames = 0;
  std::uint64_t server_errors = 0;
  std::uint64_t targets_sent = 0;
  std::uint64_t targets_dropped = 0;  // the send queue was full
  std::uint32_t throws_finished = 0;  // outcomes seen since joining
  std::uint32_t throws_caught_for = 0;
  std::string ended;  // why it stopped
  bool failed = false;
};

class SubjectClient {
 public:
  static constexpr std::size_t send_queue_limit = 256;  // targets waiting for the socket (0.25–2.5 s)

  explicit SubjectClient(ClientConfig config);
  ~SubjectClient();
  SubjectClient(const SubjectClient&) = delete;
  SubjectClient& operator=(const SubjectClient&) = delete;

  // Connects and runs until the end; returns what happened.
  ClientSummary run();
  // From any thread.
  void stop();

  // The socket's path, as printed (without the join token).
  [[nodiscard]] std::string target() const;

 private:
  class Connection;
  ClientConfig config_;
  boost::asio::io_context ioc_{1};
  std::shared_ptr<Connection> connection_;
};

}  // namespace leadtime::subject
