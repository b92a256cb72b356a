#pragma once

// The router: a request under /api, or a WebSocket upgrade, answered by its
// route of the server's table (routes.hpp) once the route's rule admits it.

#include <boost/beast/http/verb.hpp>
#include <optional>
#include <string_view>

#include "server/http/app_context.hpp"
#include "server/http/route_replies.hpp"

namespace leadtime::server {

class Handoff;

// The answer to `method` on `path` under /api: its handler's, or the 404, 405,
// 401 or 403 the table says. `query`: the target's query, without its '?';
// `authorization`: the request's Authorization header.
[[nodiscard]] ApiResponse answer_api(boost::beast::http::verb method, std::string_view path, std::string_view query,
                                     std::string_view body, std::string_view authorization, AppContext& app);

// A WebSocket upgrade to `path`: nothing once a socket has taken `connection`
// over; otherwise the refusal to send.
[[nodiscard]] std::optional<ApiResponse> answer_upgrade(std::string_view path, std::string_view query, AppContext& app,
                                                        Handoff& connection);

}  // namespace leadtime::server
