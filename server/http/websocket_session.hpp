#pragma once

// A console's WebSocket on /ws/sessions/{id}: state frames out at the stream
// rate, operator input in. A console too slow to take every frame gets the
// newest state instead of a queue of old ones, never memory (frame_socket.hpp);
// an observer that stops reading is closed (docs/sessions.md#consoles).

#include <boost/asio/ip/tcp.hpp>
#include <chrono>
#include <memory>
#include <string>

#include "server/http/frame_socket.hpp"
#include "server/session/session.hpp"

namespace leadtime::server {

class WebSocketSession : public FrameSocket, public StateSink {
 public:
  static constexpr std::size_t queue_limit = 8;            // frames held (at most one state frame waits)
  static constexpr std::size_t message_limit = 16 * 1024;  // bytes of one incoming message
  static constexpr int send_buffer_bytes = 32 * 1024;      // about 15 state frames (Linux doubles it)

  // `operates`: joined with the session's join token (or in an open practice
  // room); otherwise the console watches and its input is refused.
  // `stall_timeout`: how long an observer's frame may wait to be written
  // before the observer is closed (0: never).
  WebSocketSession(boost::asio::ip::tcp::socket&& socket, std::shared_ptr<Session> session, bool operates,
                   std::chrono::milliseconds stall_timeout);

  void send_frame(std::shared_ptr<const std::string> frame, FrameKind kind) override;
  void session_ended() override;
  void access_revoked(const std::string& why) override;

 private:
  void on_open() override;
  void on_message(std::string_view bytes, bool text) override;
  void on_stalled() override;
  void send_error(const std::string& message);
  // Tells the console why its input was not taken.
  void refuse_unless_taken(const Admission& admission);

  std::shared_ptr<Session> session_;
  bool operates_ = false;
};

}  // namespace leadtime::server
