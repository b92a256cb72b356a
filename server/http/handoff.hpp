#pragma once

#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/http/message.hpp>
#include <boost/beast/http/string_body.hpp>

namespace leadtime::server {

// The connection of a WebSocket upgrade request, handed to the socket that
// takes it over (HttpSession gives it up).
class Handoff {
 public:
  virtual ~Handoff() = default;
  // The socket, no longer the HTTP session's and without its request timer.
  [[nodiscard]] virtual boost::asio::ip::tcp::socket take_socket() = 0;
  // The upgrade request, for the WebSocket's accept to answer.
  [[nodiscard]] virtual boost::beast::http::request<boost::beast::http::string_body> take_request() = 0;
};

}  // namespace leadtime::server
