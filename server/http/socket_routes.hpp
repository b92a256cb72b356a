#pragma once

// The WebSocket upgrades: a console joins /ws/sessions/{id} (websocket_session.hpp),
// a haptic bridge /ws/sessions/{id}/haptics (haptics_socket.hpp), a replay
// plays /ws/replay/trials/{id} or /ws/replay/sessions/{id} (replay_socket.hpp).
// Each hands the connection to its socket, or refuses the upgrade.

#include <optional>

#include "server/http/app_context.hpp"
#include "server/http/route_table.hpp"

namespace leadtime::server {

// The session and whether the console operates it: the route's rule (access.hpp) found them.
[[nodiscard]] std::optional<ApiResponse> join_console(const RouteCall& call, AppContext& app, Handoff& connection);
[[nodiscard]] std::optional<ApiResponse> join_bridge(const RouteCall& call, AppContext& app, Handoff& connection);
// A trial that has run and ended, from half a second before its "go" to half a second after its outcome.
[[nodiscard]] std::optional<ApiResponse> replay_trial(const RouteCall& call, AppContext& app, Handoff& connection);
// A whole session, from its first recorded sample to its last.
[[nodiscard]] std::optional<ApiResponse> replay_session(const RouteCall& call, AppContext& app, Handoff& connection);

}  // namespace leadtime::server
