#pragma once

#include "server/http/route_table.hpp"

namespace leadtime::server {

// Every route the server answers under /api and every WebSocket upgrade
// under /ws, with who may call it (routes.cpp). Built on the first call;
// leadtime-server calls it before it listens, so a route without a rule
// stops the start (leadtime::Error naming the route).
[[nodiscard]] const RouteTable& server_routes();

}  // namespace leadtime::server
