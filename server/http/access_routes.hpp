#pragma once

// The routes of access itself (docs/access.md): who the caller's token makes
// it, the observer tokens the experimenter makes, lists and revokes, and
// each live session's watch link.

#include "server/http/app_context.hpp"
#include "server/http/route_table.hpp"

namespace leadtime::server {

// {"role": "experimenter"} or {"role": "observer", "label", "expires_at"}.
[[nodiscard]] ApiResponse get_access(const RouteCall& call, AppContext& app);

// {"observer_tokens": [...], "refusals": {reason: count}}.
[[nodiscard]] ApiResponse list_observer_tokens(const RouteCall& call, AppContext& app);
// Body {"label", "expires_in_s"?} → 201 with the token and its link, told this once.
[[nodiscard]] ApiResponse create_observer_token(const RouteCall& call, AppContext& app);
[[nodiscard]] ApiResponse revoke_observer_token(const RouteCall& call, AppContext& app);

// A live session's watch link {"session_id", "watch_token", "watch_url"}
// (nulls when it has none): read it, make a new one (the old one stops
// admitting), revoke it.
[[nodiscard]] ApiResponse get_watch_link(const RouteCall& call, AppContext& app);
// The session's join link (operates it), and a new one that revokes the old:
// its operator consoles are closed, an attached bridge is dropped.
[[nodiscard]] ApiResponse get_join_link(const RouteCall& call, AppContext& app);
[[nodiscard]] ApiResponse reissue_join_link(const RouteCall& call, AppContext& app);
// "/?session=N&token=T": what opens the console as the session's operator.
[[nodiscard]] std::string join_url(std::int64_t session_id, const std::string& join_token);
[[nodiscard]] ApiResponse create_watch_link(const RouteCall& call, AppContext& app);
[[nodiscard]] ApiResponse revoke_watch_link(const RouteCall& call, AppContext& app);

}  // namespace leadtime::server
