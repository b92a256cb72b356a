#pragma once

// The server's own part of the JSON API: health, version, the room's map,
// and teleoperation sessions (make, list, read, end, ask for a throw).

#include "server/http/app_context.hpp"
#include "server/http/route_table.hpp"

namespace leadtime::server {

[[nodiscard]] ApiResponse get_health(const RouteCall& call, AppContext& app);
[[nodiscard]] ApiResponse get_version(const RouteCall& call, AppContext& app);
// The robot site's scene; 404 when the server runs without a map.
[[nodiscard]] ApiResponse get_world(const RouteCall& call, AppContext& app);

[[nodiscard]] ApiResponse list_sessions(const RouteCall& call, AppContext& app);
// Body {"name"?, "agent"?}; the answer alone tells the join token.
[[nodiscard]] ApiResponse create_session(const RouteCall& call, AppContext& app);
[[nodiscard]] ApiResponse get_session(const RouteCall& call, AppContext& app);
[[nodiscard]] ApiResponse end_session(const RouteCall& call, AppContext& app);
// The launcher's next throw, in a catching room.
[[nodiscard]] ApiResponse request_throw(const RouteCall& call, AppContext& app);

}  // namespace leadtime::server
