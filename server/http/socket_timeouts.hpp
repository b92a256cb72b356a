#pragma once

// The timeouts of every WebSocket the server accepts: Beast's suggested ones
// for a server, with pings at half the idle timeout, so a silent peer (an
// observer console, an idle bridge) is kept while it answers them and
// dropped once it does not.

#include <boost/beast/core/role.hpp>
#include <boost/beast/websocket/stream_base.hpp>

namespace leadtime::server {

[[nodiscard]] inline boost::beast::websocket::stream_base::timeout socket_timeouts() {
  auto t = boost::beast::websocket::stream_base::timeout::suggested(boost::beast::role_type::server);
  t.keep_alive_pings = true;
  return t;
}

}  // namespace leadtime::server
