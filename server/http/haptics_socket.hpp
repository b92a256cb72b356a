#pragma once

// The haptic bridge's WebSocket on /ws/sessions/{id}/haptics (transport in
// docs/haptic-bridge.md): a JSON hello, then one binary device frame in and
// one binary handle frame out per device cycle. TCP_NODELAY; a frame that is
// not yet written when the next is due is replaced by the newer one, so a
// slow link drops stale handle states instead of queueing them.

#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core/flat_buffer.hpp>
#include <boost/beast/core/tcp_stream.hpp>
#include <boost/beast/http/message.hpp>
#include <boost/beast/http/string_body.hpp>
#include <boost/beast/websocket/stream.hpp>
#include <array>
#include <cstdint>
#include <deque>
#include <memory>
#include <string>

#include "server/session/session.hpp"
#include "shared/protocol/bridge_wire.hpp"

namespace leadtime::server {

class HapticsSocket : public std::enable_shared_from_this<HapticsSocket> {
 public:
  static constexpr std::size_t message_limit = 4096;  // bytes of one incoming message
  static constexpr std::uint64_t bad_frame_limit = 100;  // then the bridge is told and dropped

  HapticsSocket(boost::asio::ip::tcp::socket&& socket, std::shared_ptr<Session> session);
  ~HapticsSocket();

  void run(boost::beast::http::request<boost::beast::http::string_body> upgrade);

 private:
  void on_accept(const boost::system::error_code& ec);
  void do_read();
  void on_read(const boost::system::error_code& ec, std::size_t bytes);
  void on_hello(const std::string& text);
  void on_binary();
  void send_handle();
  void send_text(std::string text);
  void do_write();
  void on_write(const boost::system::error_code& ec, bool was_text);
  // Says why in an error message, then closes.
  void refuse(boost::beast::websocket::close_code code, const std::string& reason);
  void detach();

  boost::beast::websocket::stream<boost::beast::tcp_stream> ws_;
  boost::beast::flat_buffer buffer_;
  std::shared_ptr<Session> session_;
  static constexpr std::size_t text_queue_limit = 8;
  bool attached_ = false;
  bool writing_ = false;
  bool handle_pending_ = false;  // a device frame waits for its answer
  bool closing_ = false;         // no more reads; close once the queue is written
  bool close_sent_ = false;
  boost::beast::websocket::close_reason close_reason_;
  std::deque<std::string> texts_;
  std::array<std::byte, bridge_wire::max_frame_size> frame_out_{};
  std::uint64_t bad_frames_ = 0;
};

}  // namespace leadtime::server
