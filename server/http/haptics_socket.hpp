#pragma once

// The haptic bridge's WebSocket on /ws/sessions/{id}/haptics (transport in
// docs/haptic-bridge.md): a JSON hello, then one binary device frame in and
// one binary handle frame out per device cycle. A handle frame not yet
// written when the next is due is replaced by the newer one (a state frame,
// frame_socket.hpp), so a slow link drops stale handle states instead of
// queueing them.

#include <boost/asio/ip/tcp.hpp>
#include <cstdint>
#include <memory>
#include <string>

#include "server/http/frame_socket.hpp"
#include "server/session/session.hpp"

namespace leadtime::server {

class HapticsSocket : public FrameSocket {
 public:
  static constexpr std::size_t queue_limit = 8;          // frames held (at most one handle frame waits)
  static constexpr std::size_t message_limit = 4096;     // bytes of one incoming message
  static constexpr std::uint64_t bad_frame_limit = 100;  // then the bridge is told and dropped

  HapticsSocket(boost::asio::ip::tcp::socket&& socket, std::shared_ptr<Session> session);
  ~HapticsSocket() override;

 private:
  void on_open() override {}
  void on_message(std::string_view bytes, bool text) override;
  void on_gone() override { detach(); }
  void on_hello(std::string_view text);
  void on_binary(std::string_view bytes);
  void send_handle();
  void send_text(std::string text);
  // Says why in an error message, then closes.
  void refuse(boost::beast::websocket::close_code code, const std::string& reason);
  void detach();

  std::shared_ptr<Session> session_;
  bool attached_ = false;
  std::uint64_t join_generation_ = 0;  // the session's join token it attached with (Session::join_generation)
  std::uint64_t bad_frames_ = 0;
};

}  // namespace leadtime::server
