#pragma once

// Who may do what (docs/access.md):
// - the experimenter's token (Authorization: Bearer …) for every write to the
//   study data, every export and a subject's identity, and to create or end
//   teleoperation sessions;
// - a session's join token (given when the session is made) to operate it:
//   a console or haptic bridge joins /ws/sessions/{id}?token=…; a console
//   without one watches read-only;
// - everyone else (observers) reads.
// `open_practice` lets anyone create and operate sessions (a demo or a
// practice room, never a study).
// Every route of the table (server/http/routes.cpp) names one rule, a Who.

#include <boost/beast/http/verb.hpp>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

namespace leadtime::server {

struct AppContext;
struct ApiResponse;
struct RouteCall;

// Who may call a route.
enum class Who : std::uint8_t {
  unset,                     // no rule: the route table refuses to be built
  anyone,                    // observers included
  experimenter,              // the experimenter's token
  experimenter_or_practice,  // the experimenter's token; anyone in an open practice room
  experimenter_or_operator,  // the experimenter's or the session's join token; anyone in an open practice room
  watcher_or_operator,       // WebSocket: anyone watches; the join token (or an open practice room) operates
  session_operator,          // WebSocket: the session's join token; anyone in an open practice room
};

// "experimenter_or_practice": the rule's name in --print-routes.
[[nodiscard]] std::string_view to_string(Who who) noexcept;
// The rule in words.
[[nodiscard]] std::string_view describe(Who who) noexcept;

// Reads the experimenter token from `file`, or makes one there (mode 0600)
// when there is no such file. Throws leadtime::Error naming the file when it
// cannot, or when the file holds no usable token (at least 32 characters of
// [A-Za-z0-9_-], one line).
[[nodiscard]] std::string load_or_create_token(const std::filesystem::path& file, bool& created);

// Constant-time equality of two tokens.
[[nodiscard]] bool same_token(std::string_view a, std::string_view b) noexcept;

// The token of an "Authorization: Bearer TOKEN" header; nothing otherwise.
[[nodiscard]] std::optional<std::string_view> bearer_token(std::string_view authorization) noexcept;

// Applies `who` to `call`: nothing when it may go on, otherwise the 401 or 403
// to send (or, for a WebSocket to a session that is not active, the 404).
// API routes read the token from `authorization`; WebSocket routes
// (`upgrade`) from ?token=, and set call.session and call.operates.
[[nodiscard]] std::optional<ApiResponse> admit(Who who, RouteCall& call, std::string_view authorization, bool upgrade,
                                               const AppContext& app);

}  // namespace leadtime::server
