#pragma once

// How every HTTP and WebSocket session reports a failed operation (Beast's
// `fail(ec, what)`): a peer that closed, reset or timed out, or an operation
// we cancelled, is normal and stays quiet; anything else is one log line.

#include <boost/asio/error.hpp>
#include <boost/beast/core/error.hpp>
#include <boost/beast/http/error.hpp>
#include <boost/beast/websocket/error.hpp>
#include <spdlog/spdlog.h>

namespace leadtime::server {

inline void report_socket_failure(const char* who, const boost::system::error_code& ec, const char* what) {
  namespace asio = boost::asio;
  namespace beast = boost::beast;
  if (ec == asio::error::operation_aborted || ec == beast::error::timeout || ec == beast::http::error::end_of_stream ||
      ec == beast::websocket::error::closed || ec == asio::error::connection_reset || ec == asio::error::eof) {
    return;
  }
  spdlog::warn("{} {}: {}", who, what, ec.message());
}

}  // namespace leadtime::server
