#pragma once

// The base of the server's WebSockets — a console's (websocket_session.hpp),
// a haptic bridge's (haptics_socket.hpp), a replay's (replay_socket.hpp):
// the stream, the accept, TCP_NODELAY, the read loop, the bounded send queue
// in which a newer state frame replaces an unsent older one (send_queue.hpp),
// the close, one fail() (socket_failure.hpp), and, where a subclass asks,
// the cut of a peer that stops reading.

#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core/flat_buffer.hpp>
#include <boost/beast/core/tcp_stream.hpp>
#include <boost/beast/http/message.hpp>
#include <boost/beast/http/string_body.hpp>
#include <boost/beast/websocket/rfc6455.hpp>
#include <boost/beast/websocket/stream.hpp>
#include <chrono>
#include <cstddef>
#include <memory>
#include <string>
#include <string_view>

#include "server/http/send_queue.hpp"
#include "server/session/state_sink.hpp"

namespace leadtime::server {

class FrameSocket : public std::enable_shared_from_this<FrameSocket> {
 public:
  struct Limits {
    std::size_t queue_limit = 8;       // frames held, the one being written included (at least 2)
    std::size_t message_limit = 4096;  // bytes of one incoming message
    int send_buffer_bytes = 0;         // the kernel's send buffer; 0 keeps the system's
    // A frame that has waited this long to be written (the peer does not
    // read) cuts the connection; 0 never does.
    std::chrono::milliseconds stall_timeout{0};
  };
  using Encoding = SendQueue::Encoding;

  virtual ~FrameSocket() = default;
  FrameSocket(const FrameSocket&) = delete;
  FrameSocket& operator=(const FrameSocket&) = delete;

  // Answers the upgrade; then on_open(), then the read loop.
  void run(boost::beast::http::request<boost::beast::http::string_body> upgrade);

 protected:
  // `who` names the socket in failure reports ("websocket", "haptic bridge", "replay").
  FrameSocket(boost::asio::ip::tcp::socket&& socket, const char* who, Limits limits);

  // The upgrade is answered; reading starts after this unless it closed.
  virtual void on_open() = 0;
  // One whole incoming message, text or binary.
  virtual void on_message(std::string_view bytes, bool text) = 0;
  // The peer is gone: a read or a write failed (a close among them). May come twice.
  virtual void on_gone() {}
  // The peer stopped reading past Limits::stall_timeout: the connection is cut next.
  virtual void on_stalled() {}

  void send(std::shared_ptr<const std::string> frame, FrameKind kind, Encoding encoding = Encoding::text);
  // Takes no more frames, writes those already held, then closes with `reason`.
  void close(const boost::beast::websocket::close_reason& reason);
  // Accepted, not failed, not closing: frames sent now are written.
  [[nodiscard]] bool open() const noexcept { return open_ && !closing_; }
  // The client's IP address, as text ("" once the connection is gone).
  [[nodiscard]] std::string peer_address() const;

  // The executor (strand) of the connection, for a subclass's timers.
  [[nodiscard]] boost::beast::tcp_stream::executor_type executor() { return ws_.get_executor(); }

  template <class Derived>
  [[nodiscard]] std::shared_ptr<Derived> self() {
    return std::static_pointer_cast<Derived>(shared_from_this());
  }

 private:
  void on_accept(const boost::system::error_code& ec);
  void do_read();
  void on_read(const boost::system::error_code& ec);
  void do_write();
  void on_write(const boost::system::error_code& ec);
  void fail(const boost::system::error_code& ec, const char* what) const;
  // True when the frame being written has waited past the stall timeout.
  [[nodiscard]] bool stalled() const noexcept;
  // Drops what is unsent and resets the connection: a peer that does not
  // read would never take a close frame either.
  void cut();

  boost::beast::websocket::stream<boost::beast::tcp_stream> ws_;
  boost::beast::flat_buffer buffer_;
  const char* who_;
  Limits limits_;
  SendQueue queue_;
  bool open_ = false;
  bool closing_ = false;
  bool close_sent_ = false;
  std::chrono::steady_clock::time_point write_started_{};
  boost::beast::websocket::close_reason close_reason_;
};

}  // namespace leadtime::server
