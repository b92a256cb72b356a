#include "server/http/frame_socket.hpp"

#include "server/http/socket_failure.hpp"
#include "server/http/socket_timeouts.hpp"
#include "server/http/websocket_io.hpp"

namespace leadtime::server {

namespace asio = boost::asio;
namespace beast = boost::beast;

FrameSocket::FrameSocket(asio::ip::tcp::socket&& socket, const char* who, Limits limits)
    : ws_(std::move(socket)), who_(who), limits_(limits), queue_(limits.queue_limit) {}

void FrameSocket::run(beast::http::request<beast::http::string_body> upgrade) {
  boost::system::error_code ignored;
  auto& socket = beast::get_lowest_layer(ws_).socket();
  socket.set_option(asio::ip::tcp::no_delay(true), ignored);
  // A small kernel send buffer keeps a peer that falls behind from being fed
  // seconds of old frames from there: they wait here, where newer ones replace them.
  if (limits_.send_buffer_bytes > 0)
    socket.set_option(asio::socket_base::send_buffer_size(limits_.send_buffer_bytes), ignored);
  ws_.set_option(socket_timeouts());
  ws_.read_message_max(limits_.message_limit);
  websocket_io::async_accept(
      ws_, std::make_shared<const websocket_io::Request>(std::move(upgrade)),
      {shared_from_this(), [](FrameSocket& s, const auto& ec, std::size_t) { s.on_accept(ec); }});
}

void FrameSocket::on_accept(const boost::system::error_code& ec) {
  if (ec) return fail(ec, "accept");
  open_ = true;
  on_open();
  if (!closing_) do_read();
}

void FrameSocket::do_read() {
  websocket_io::async_read(ws_, buffer_,
                           {shared_from_this(), [](FrameSocket& s, const auto& ec, std::size_t) { s.on_read(ec); }});
}

void FrameSocket::on_read(const boost::system::error_code& ec) {
  if (ec) {
    open_ = false;
    on_gone();
    return fail(ec, "read");
  }
  if (closing_) return;  // the close reads what still comes
  const auto data = buffer_.cdata();
  on_message(std::string_view(static_cast<const char*>(data.data()), data.size()), ws_.got_text());
  buffer_.consume(buffer_.size());
  if (!closing_) do_read();
}

void FrameSocket::send(std::shared_ptr<const std::string> frame, FrameKind kind, Encoding encoding) {
  if (!open()) return;
  if (stalled()) return cut();
  queue_.push({std::move(frame), kind, encoding});
  do_write();
}

void FrameSocket::close(const beast::websocket::close_reason& reason) {
  if (!open()) return;
  if (stalled()) return cut();
  closing_ = true;
  close_reason_ = reason;
  do_write();
}

void FrameSocket::do_write() {
  if (queue_.writing() || close_sent_) return;
  if (queue_.empty()) {
    if (!closing_) return;
    close_sent_ = true;
    websocket_io::async_close(ws_, close_reason_, {shared_from_this(), [](FrameSocket&, const auto&, std::size_t) {}});
    return;
  }
  queue_.start_writing();
  write_started_ = std::chrono::steady_clock::now();
  ws_.text(queue_.front().encoding == Encoding::text);
  websocket_io::async_write(ws_, asio::buffer(*queue_.front().bytes),
                            {shared_from_this(), [](FrameSocket& s, const auto& ec, std::size_t) { s.on_write(ec); }});
}

void FrameSocket::on_write(const boost::system::error_code& ec) {
  if (ec) {
    open_ = false;
    queue_.clear();
    on_gone();
    return fail(ec, "write");
  }
  queue_.written();
  do_write();
}

bool FrameSocket::stalled() const noexcept {
  return limits_.stall_timeout > std::chrono::milliseconds{0} && queue_.writing() &&
         std::chrono::steady_clock::now() - write_started_ > limits_.stall_timeout;
}

void FrameSocket::cut() {
  on_stalled();
  open_ = false;
  auto& stream = beast::get_lowest_layer(ws_);
  boost::system::error_code ignored;
  stream.socket().set_option(asio::socket_base::linger(true, 0), ignored);
  // The pending read and write end with operation_aborted (on_gone, no report).
  stream.close();
}

std::string FrameSocket::peer_address() const {
  boost::system::error_code ec;
  const auto peer = beast::get_lowest_layer(ws_).socket().remote_endpoint(ec);
  return ec ? std::string() : peer.address().to_string();
}

void FrameSocket::fail(const boost::system::error_code& ec, const char* what) const {
  report_socket_failure(who_, ec, what);
}

}  // namespace leadtime::server
