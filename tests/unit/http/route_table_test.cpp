#include "server/http/route_table.hpp"

#include <gtest/gtest.h>

#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "server/http/routes.hpp"
#include "shared/core/error.hpp"

namespace leadtime::server {
namespace {

namespace http = boost::beast::http;
using enum http::verb;

ApiResponse answer_nothing(const RouteCall&, AppContext&) {
  return reply(http::status::no_content, nullptr);
}
std::optional<ApiResponse> take_nothing(const RouteCall&, AppContext&, Handoff&) {
  return std::nullopt;
}

// The 404 or 405 a lookup answers; the test fails when it found a route.
ApiResponse refusal_of(const std::variant<RouteTable::Match, ApiResponse>& found) {
  const auto* r = std::get_if<ApiResponse>(&found);
  EXPECT_NE(r, nullptr) << "a route was found";
  return r != nullptr ? *r : ApiResponse{};
}

std::string error_of(const ApiResponse& r) {
  return r.body.value("error", std::string("-"));
}

// Every route the server answers, with who may call it (docs/access.md).
// A route added to routes.cpp, or a rule changed, must be added or changed here too.
TEST(ServerRoutes, ListsEveryRouteWithWhoMayCallIt) {
  using Row = std::tuple<std::string, std::string, std::string>;
  const std::vector<Row> expected = {
      {"GET", "/api/health", "anyone"},
      {"GET", "/api/version", "anyone"},
      {"GET", "/api/world", "anyone"},
      {"GET", "/api/access", "reader"},
      {"GET", "/api/observer-tokens", "experimenter"},
      {"POST", "/api/observer-tokens", "experimenter"},
      {"DELETE", "/api/observer-tokens/{id}", "experimenter"},
      {"GET", "/api/sessions", "anyone"},
      {"POST", "/api/sessions", "experimenter_or_practice"},
      {"GET", "/api/sessions/{id}", "anyone"},
      {"DELETE", "/api/sessions/{id}", "experimenter_or_practice"},
      {"POST", "/api/sessions/{id}/throws", "experimenter_or_operator"},
      {"GET", "/api/sessions/{id}/samples", "reader"},
      {"GET", "/api/sessions/{id}/watch-link", "experimenter"},
      {"POST", "/api/sessions/{id}/watch-link", "experimenter"},
      {"DELETE", "/api/sessions/{id}/watch-link", "experimenter"},
      {"GET", "/api/sessions/{id}/join-link", "experimenter"},
      {"POST", "/api/sessions/{id}/join-link", "experimenter"},
      {"GET", "/api/protocols", "anyone"},
      {"GET", "/api/studies", "reader"},
      {"POST", "/api/studies", "experimenter"},
      {"GET", "/api/studies/{id}", "reader"},
      {"DELETE", "/api/studies/{id}", "experimenter"},
      {"POST", "/api/studies/{id}/archive", "experimenter"},
      {"GET", "/api/studies/{id}/sessions", "reader"},
      {"POST", "/api/studies/{id}/sessions", "experimenter"},
      {"GET", "/api/studies/{id}/trials", "reader"},
      {"GET", "/api/studies/{id}/subjects", "reader"},
      {"POST", "/api/studies/{id}/subjects", "experimenter"},
      {"GET", "/api/studies/{id}/analyses", "reader"},
      {"GET", "/api/subjects/{id}", "reader"},
      {"PATCH", "/api/subjects/{id}", "experimenter"},
      {"DELETE", "/api/subjects/{id}", "experimenter"},
      {"GET", "/api/subjects/{id}/identity", "experimenter"},
      {"GET", "/api/subjects/{id}/identity/history", "experimenter"},
      {"POST", "/api/subjects/{id}/archive", "experimenter"},
      {"GET", "/api/study-sessions/{id}", "reader"},
      {"GET", "/api/study-sessions/{id}/notes", "reader"},
      {"POST", "/api/study-sessions/{id}/notes", "experimenter"},
      {"POST", "/api/study-sessions/{id}/start", "experimenter"},
      {"POST", "/api/study-sessions/{id}/pause", "experimenter"},
      {"POST", "/api/study-sessions/{id}/resume", "experimenter"},
      {"POST", "/api/study-sessions/{id}/abort", "experimenter"},
      {"POST", "/api/study-sessions/{id}/go", "experimenter"},
      {"POST", "/api/study-sessions/{id}/cancel", "experimenter"},
      {"GET", "/api/trials/{id}", "reader"},
      {"POST", "/api/trials/{id}/redo", "experimenter"},
      {"GET", "/api/trials/{id}/samples", "reader"},
      {"GET", "/api/exports", "experimenter"},
      {"POST", "/api/exports", "experimenter"},
      {"GET", "/api/exports/{id}", "experimenter"},
      {"GET", "/api/exports/{id}/file", "experimenter"},
      {"GET", "/ws/sessions/{id}", "watcher_or_operator"},
      {"GET", "/ws/sessions/{id}/haptics", "session_operator"},
      {"GET", "/ws/replay/trials/{id}", "reader"},
      {"GET", "/ws/replay/sessions/{id}", "reader"},
  };
  std::vector<Row> listed;
  for (const Route& r : server_routes().routes()) {
    EXPECT_NE(r.who, Who::unset) << route_name(r);
    listed.emplace_back(std::string(http::to_string(r.method)), std::string(r.pattern), std::string(to_string(r.who)));
  }
  EXPECT_EQ(listed, expected);
  EXPECT_EQ(listed.size(), 56u);
}

TEST(ServerRoutes, EveryWriteNeedsAToken) {
  int writes = 0;
  for (const Route& r : server_routes().routes()) {
    if (r.method == get) continue;
    ++writes;
    EXPECT_NE(r.who, Who::anyone) << route_name(r) << " writes without a token";
    EXPECT_NE(r.who, Who::unset) << route_name(r);
  }
  EXPECT_EQ(writes, 25);
}

TEST(ServerRoutes, PrintThemselvesAsJson) {
  const nlohmann::json list = server_routes().to_json();
  ASSERT_EQ(list.size(), 56u);
  EXPECT_EQ(
      list[0],
      (nlohmann::json{
          {"method", "GET"}, {"path", "/api/health"}, {"who", "anyone"}, {"rule", "anyone"}, {"websocket", false}}));
  EXPECT_EQ(list[53]["path"], "/ws/sessions/{id}/haptics");
  EXPECT_EQ(list[53]["who"], "session_operator");
  EXPECT_EQ(list[53]["websocket"], true);
}

TEST(RouteTable, ARouteThatSaysNotWhoMayCallItStopsTheTable) {
  try {
    // No .who: a route added without a rule.
    const RouteTable table({{get, "/api/ok", Who::anyone, answer_nothing},
                            Route{.method = post, .pattern = "/api/studies/{id}/rename", .handler = answer_nothing}});
    FAIL() << "a route without a rule was taken";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()),
              "route table: POST /api/studies/{id}/rename has no rule for who may call it: give "
              "it one (a Who, server/http/access.hpp)");
  }
}

TEST(RouteTable, MalformedOrAmbiguousTablesAreRefusedNamingTheRoute) {
  const auto refused = [](std::vector<Route> routes) -> std::string {
    try {
      const RouteTable table(std::move(routes));
    } catch (const Error& e) {
      return e.what();
    }
    return "taken";
  };
  EXPECT_EQ(refused({{get, "/api/x", Who::anyone, {}}}), "route table: GET /api/x has no handler");
  EXPECT_EQ(refused({{get, "/api/x", Who::anyone, answer_nothing}, {get, "/api/x", Who::experimenter, answer_nothing}}),
            "route table: GET /api/x is there twice");
  EXPECT_EQ(refused({{get, "/api/{id}/{id}", Who::anyone, answer_nothing}}),
            "route table: GET /api/{id}/{id}: a pattern has at most one {id}");
  EXPECT_EQ(refused({{get, "/api/{name}", Who::anyone, answer_nothing}}),
            "route table: GET /api/{name}: segment '{name}' is neither a name nor {id}");
  EXPECT_EQ(refused({{get, "api/x", Who::anyone, answer_nothing}}),
            "route table: GET api/x: a pattern starts with '/'");
  EXPECT_EQ(refused({{get, "/api/studies/{id}", Who::anyone, answer_nothing},
                     {get, "/api/studies/archived", Who::anyone, answer_nothing}}),
            "route table: /api/studies/archived and /api/studies/{id} both match one path");
  EXPECT_EQ(refused({{get, "/api/x/{id}", Who::anyone, answer_nothing, "no x '{id}'"},
                     {post, "/api/x/{id}", Who::experimenter, answer_nothing}}),
            "route table: POST /api/x/{id} and GET /api/x/{id} share a pattern, so their bad_id and kind (API or "
            "WebSocket) must agree");
  EXPECT_EQ(refused({{post, "/ws/x", Who::anyone, take_nothing}}),
            "route table: POST /ws/x: a WebSocket upgrade is a GET");
}

TEST(RouteTable, NoSuchPathIs404AndNoSuchMethod405WithAllow) {
  const RouteTable table({{delete_, "/api/things/{id}", Who::experimenter, answer_nothing, "no thing '{id}' at {path}"},
                          {get, "/api/things/{id}", Who::anyone, answer_nothing, "no thing '{id}' at {path}"},
                          {patch, "/api/things/{id}", Who::experimenter, answer_nothing, "no thing '{id}' at {path}"},
                          {get, "/api/things/{id}/parts", Who::anyone, answer_nothing},
                          {get, "/ws/things/{id}", Who::anyone, take_nothing}});
  const auto none = refusal_of(table.find(get, "/api/nope", false));
  EXPECT_EQ(none.status, http::status::not_found);
  EXPECT_EQ(error_of(none), "no route for GET /api/nope");

  const auto put_thing = refusal_of(table.find(put, "/api/things/12", false));
  EXPECT_EQ(put_thing.status, http::status::method_not_allowed);
  EXPECT_EQ(put_thing.allow, "GET, PATCH, DELETE");
  EXPECT_EQ(error_of(put_thing), "PUT is not allowed on /api/things/12 (allowed: GET, PATCH, DELETE)");

  // An {id} that is no positive whole number: the route's message, before the method is looked at.
  for (const auto method : {get, put}) {
    const auto bad = refusal_of(table.find(method, "/api/things/x1", false));
    EXPECT_EQ(bad.status, http::status::not_found);
    EXPECT_EQ(error_of(bad), "no thing 'x1' at /api/things/x1");
  }
  // A route without such a message matches no such path.
  EXPECT_EQ(error_of(refusal_of(table.find(get, "/api/things/0/parts", false))),
            "no route for GET /api/things/0/parts");
  EXPECT_EQ(error_of(refusal_of(table.find(get, "/api/things/", false))), "no route for GET /api/things/");

  const auto found = table.find(get, "/api/things/12/parts", false);
  ASSERT_TRUE(std::holds_alternative<RouteTable::Match>(found));
  const auto& m = std::get<RouteTable::Match>(found);
  EXPECT_EQ(m.route->pattern, "/api/things/{id}/parts");
  EXPECT_EQ(m.id, 12);
  EXPECT_EQ(m.id_text, "12");

  // WebSocket routes answer upgrades only, API routes everything else.
  EXPECT_TRUE(std::holds_alternative<RouteTable::Match>(table.find(get, "/ws/things/3", true)));
  EXPECT_EQ(error_of(refusal_of(table.find(get, "/ws/things/3", false))), "no route for GET /ws/things/3");
  EXPECT_EQ(error_of(refusal_of(table.find(get, "/api/things/3", true))), "no WebSocket route /api/things/3");
}

TEST(RouteTable, IdsArePositiveWholeNumbers) {
  EXPECT_EQ(parse_id("1").value_or(-1), 1);
  EXPECT_EQ(parse_id("9223372036854775807").value_or(-1), 9223372036854775807);
  for (const char* bad : {"", "0", "-3", "+3", "3a", "1.5", "9223372036854775808", " 3"})
    EXPECT_FALSE(parse_id(bad).has_value()) << bad;
}

}  // namespace
}  // namespace leadtime::server
