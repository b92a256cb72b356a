#pragma once

// The WebSocket operations of the server's sockets (consoles, haptic
// bridges, replays), compiled once in websocket_io.cpp. Beast's composed
// operations are templates on their completion handler: called with each
// socket's own lambdas, every socket's file compiled its own copies of them
// (seconds of compile time each). Here every handler is one type, Completion.

#include <boost/asio/buffer.hpp>
#include <boost/beast/core/flat_buffer.hpp>
#include <boost/beast/core/tcp_stream.hpp>
#include <boost/beast/http/message.hpp>
#include <boost/beast/http/string_body.hpp>
#include <boost/beast/websocket/stream.hpp>
#include <cstddef>
#include <memory>
#include <type_traits>

namespace leadtime::server::websocket_io {

using Stream = boost::beast::websocket::stream<boost::beast::tcp_stream>;
using Request = boost::beast::http::request<boost::beast::http::string_body>;

// What an operation calls when it ends: on_done(socket, ec, bytes) on the
// socket object, which it keeps alive until then. on_done captures nothing
// (the socket is its first argument), so no handler allocates, e.g.
//   {shared_from_this(), [](Console& c, const error_code& ec, std::size_t n) { c.on_read(ec, n); }}
class Completion {
 public:
  template <class Socket, class OnDone>
  Completion(std::shared_ptr<Socket> socket, OnDone)
      : socket_(std::move(socket)), call_([](void* s, const boost::system::error_code& ec, std::size_t bytes) {
          OnDone{}(*static_cast<Socket*>(s), ec, bytes);
        }) {
    static_assert(std::is_empty_v<OnDone>, "on_done must capture nothing: the socket is its first argument");
  }

  void operator()(const boost::system::error_code& ec, std::size_t bytes = 0) const { call_(socket_.get(), ec, bytes); }

 private:
  std::shared_ptr<void> socket_;
  void (*call_)(void* socket, const boost::system::error_code& ec, std::size_t bytes);
};

// Answers the upgrade request, kept alive until the answer is written.
void async_accept(Stream& ws, std::shared_ptr<const Request> upgrade, Completion done);
// One whole message into `buffer`.
void async_read(Stream& ws, boost::beast::flat_buffer& buffer, Completion done);
// One message, text or binary as ws.text()/ws.binary() last said.
void async_write(Stream& ws, boost::asio::const_buffer message, Completion done);
void async_close(Stream& ws, const boost::beast::websocket::close_reason& reason, Completion done);

}  // namespace leadtime::server::websocket_io
