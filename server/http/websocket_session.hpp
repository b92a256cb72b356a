#pragma once

// A console's WebSocket on /ws/sessions/{id}: state frames out at the stream
// rate, operator input in. TCP_NODELAY; a console too slow to take every
// frame gets the newest state instead of a queue of old ones, never memory.

#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core/flat_buffer.hpp>
#include <boost/beast/core/tcp_stream.hpp>
#include <boost/beast/http/message.hpp>
#include <boost/beast/http/string_body.hpp>
#include <boost/beast/websocket/stream.hpp>
#include <deque>
#include <memory>
#include <string>

#include "server/session/session.hpp"

namespace leadtime::server {

class WebSocketSession : public StateSink, public std::enable_shared_from_this<WebSocketSession> {
 public:
  static constexpr std::size_t queue_limit = 8;          // frames waiting to be written (at most one state frame)
  static constexpr std::size_t message_limit = 16 * 1024;  // bytes of one incoming message
  static constexpr int send_buffer_bytes = 32 * 1024;       // about 15 state frames (Linux doubles it)

  // `operates`: joined with the session's join token (or in an open practice
  // room); otherwise the console watches and its input is refused.
  WebSocketSession(boost::asio::ip::tcp::socket&& socket, std::shared_ptr<Session> session, bool operates);

  void run(boost::beast::http::request<boost::beast::http::string_body> upgrade);
  void send_frame(std::shared_ptr<const std::string> frame, FrameKind kind) override;
  void session_ended() override;

 private:
  void on_accept(const boost::system::error_code& ec);
  void do_read();
  void on_read(const boost::system::error_code& ec, std::size_t bytes);
  void do_write();
  void on_write(const boost::system::error_code& ec, std::size_t bytes);
  void send_error(const std::string& message);
  // Tells the console why its input was not taken.
  void refuse_unless_taken(const Admission& admission);

  boost::beast::websocket::stream<boost::beast::tcp_stream> ws_;
  boost::beast::flat_buffer buffer_;
  std::shared_ptr<Session> session_;
  bool operates_ = false;
  struct Outgoing {
    std::shared_ptr<const std::string> frame;
    FrameKind kind;
  };
  std::deque<Outgoing> queue_;  // front: being written
  bool open_ = false;
  bool closing_ = false;
};

}  // namespace leadtime::server
