#pragma once

// The routes of the server as one table of {method, path pattern, who may,
// handler} (server/http/routes.cpp holds the server's). The router derives
// 404 (no such path), 405 with Allow (the path has no such method), and,
// through the route's rule (access.hpp), 401 and 403 from it. A route that
// says not who may call it stops the table from being built: deny by default.

#include <boost/beast/http/verb.hpp>
#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string_view>
#include <variant>
#include <vector>

#include "server/http/access.hpp"
#include "server/http/query.hpp"
#include "server/http/route_replies.hpp"

namespace leadtime::server {

struct AppContext;
class Session;
class Handoff;

// A request as the router hands it to its route's handler.
struct RouteCall {
  boost::beast::http::verb method = boost::beast::http::verb::unknown;
  std::string_view path;
  std::int64_t id = 0;       // the pattern's {id}; 0 when it has none
  std::string_view id_text;  // the {id} as the path spells it
  const Query& query;
  std::string_view body;
  // What a join-token rule found (WebSockets): the active session, and
  // whether the caller operates it or watches.
  std::shared_ptr<Session> session = nullptr;
  bool operates = false;
  // Whom the rule admitted: for a session's WebSocket, Caller::operator_ (its
  // join token), Caller::watcher (its watch link) or Caller::nobody (an open
  // practice room); with operates false the console only watches.
  Caller caller = Caller::nobody;
  std::int64_t observer_token_id = 0;  // Caller::observer: which token

  // The body as JSON (json_body): {} when empty, a Refusal (400) when malformed.
  [[nodiscard]] nlohmann::json json() const { return json_body(body); }
};

// Answers a request under /api.
using ApiHandler = ApiResponse (*)(const RouteCall& call, AppContext& app);
// Answers a WebSocket upgrade: hands the connection to a socket and returns
// nothing, or returns the refusal to send.
using UpgradeHandler = std::optional<ApiResponse> (*)(const RouteCall& call, AppContext& app, Handoff& connection);

struct Route {
  boost::beast::http::verb method = boost::beast::http::verb::unknown;
  // "/api/studies/{id}/subjects": literal segments, and at most one {id}, a
  // positive whole number (parse_id).
  std::string_view pattern;
  Who who = Who::unset;
  std::variant<std::monostate, ApiHandler, UpgradeHandler> handler;
  // The 404's message when the path's {id} is not a positive whole number,
  // "{id}" and "{path}" replaced; empty: such a path matches no route.
  std::string_view bad_id = {};
};

class RouteTable {
 public:
  // Throws leadtime::Error naming the route ("GET /api/x") that has no rule
  // or no handler, a pattern that is not "/…" of literal segments and at
  // most one {id}, a method and pattern given twice, two patterns one path
  // could match, or a pattern whose routes disagree on bad_id.
  explicit RouteTable(std::vector<Route> routes);

  struct Match {
    const Route* route = nullptr;
    std::int64_t id = 0;
    std::string_view id_text;
  };
  // The route of `method` on `path` (without its query) among the WebSocket
  // routes (`upgrade`) or the API's; otherwise the 404 or the 405 to send.
  [[nodiscard]] std::variant<Match, ApiResponse> find(boost::beast::http::verb method, std::string_view path,
                                                      bool upgrade) const;

  [[nodiscard]] const std::vector<Route>& routes() const noexcept { return routes_; }
  // [{"method", "path", "who", "rule", "websocket"}] in the table's order
  // (leadtime-server --print-routes).
  [[nodiscard]] nlohmann::json to_json() const;

 private:
  struct Pattern {
    std::vector<std::string_view> segments;  // after the leading '/'
    std::size_t id_at = 0;                   // index of {id}; segments.size() when none
  };
  [[nodiscard]] std::optional<std::string_view> match(const Pattern& p, std::string_view path) const;

  std::vector<Route> routes_;
  std::vector<Pattern> patterns_;  // one per route
};

// The {id} of a path: a positive whole number, or nothing.
[[nodiscard]] std::optional<std::int64_t> parse_id(std::string_view text) noexcept;

// "GET /api/studies/{id}": a route as messages and lists name it.
[[nodiscard]] std::string route_name(const Route& route);

}  // namespace leadtime::server
