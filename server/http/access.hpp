#pragma once

// Who may do what (docs/access.md):
// - the experimenter's token (Authorization: Bearer …) for every write to the
//   study data, every export and a subject's identity, to create or end
//   teleoperation sessions, and to make observer tokens and watch links;
// - the experimenter's token or an observer token (access_tokens.hpp) to
//   read the study data: subjects, schedules, notes, trials, recorded
//   streams, analyses, replays;
// - a session's join token (given when the session is made) to operate it:
//   a console or haptic bridge joins /ws/sessions/{id}?token=…; a console
//   with the session's watch link (?watch=…) watches it read-only;
// - anyone: the server's health and version, its map, the protocol
//   templates and the list of sessions (without subject data).
// `open_practice` lets anyone create, operate and watch sessions (a demo or
// a practice room, never a study); the study data still need a token.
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
struct ServerConfig;
struct RouteCall;

// Who may call a route.
enum class Who : std::uint8_t {
  unset,                     // no rule: the route table refuses to be built
  anyone,                    // no token
  reader,                    // the experimenter's token or an observer token (a WebSocket: in ?token=)
  experimenter,              // the experimenter's token
  experimenter_or_practice,  // the experimenter's token; anyone in an open practice room
  experimenter_or_operator,  // the experimenter's or the session's join token; anyone in an open practice room
  watcher_or_operator,       // WebSocket: the watch link watches; the join token (or an open practice room) operates
  session_operator,          // WebSocket: the session's join token; anyone in an open practice room
};

// Whom a rule found the caller to be (RouteCall::caller).
enum class Caller : std::uint8_t {
  nobody,        // no token: a route open to anyone, or an open practice room
  experimenter,  // the experimenter's token
  observer,      // an observer token (reads only)
  operator_,     // the session's join token
  watcher,       // the session's watch link
};

// "experimenter_or_practice": the rule's name in --print-routes.
[[nodiscard]] std::string_view to_string(Who who) noexcept;
// "experimenter", "observer": the role GET /api/access names, kept with what the caller changed.
[[nodiscard]] std::string_view to_string(Caller caller) noexcept;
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
// (`upgrade`) from ?token= (or ?watch=), and set call.session and
// call.operates. Sets call.caller. A refusal names the route and what it
// needs, and never a server path.
[[nodiscard]] std::optional<ApiResponse> admit(Who who, RouteCall& call, std::string_view authorization, bool upgrade,
                                               const AppContext& app);

// `text` with every file and folder of the server's configuration (its
// database and the folder beside it, console, exports, token and key files,
// map, protocols, migrations) replaced by what it is, e.g. "<database>": a
// message sent over HTTP never says where the server keeps its files.
[[nodiscard]] std::string without_server_paths(std::string text, const ServerConfig& config);

}  // namespace leadtime::server
