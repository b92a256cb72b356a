// The router's refusals on the server's own table, through answer_api and
// answer_upgrade with a server that has sessions but no studies or exports:
// what a rule refuses is refused before any handler runs.

#include "server/http/api_router.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <filesystem>

#include "server/http/handoff.hpp"
#include "server/http/routes.hpp"
#include "server/session/session_registry.hpp"
#include "server/storage/migrations.hpp"
#include "shared/protocol/link_key.hpp"

namespace leadtime::server {
namespace {

namespace fs = std::filesystem;
namespace http = boost::beast::http;

const std::string experimenter_token(64, 'e');

// An upgrade no socket may take: the tests here expect refusals only.
class NoHandoff final : public Handoff {
 public:
  boost::asio::ip::tcp::socket take_socket() override {
    ADD_FAILURE() << "a refused upgrade took the socket";
    return boost::asio::ip::tcp::socket(ioc_);
  }
  http::request<http::string_body> take_request() override { return {}; }

 private:
  boost::asio::io_context ioc_;
};

class RouteAccess : public ::testing::Test {
 protected:
  static fs::path database_file() {
    return fs::temp_directory_path() / ("leadtime-route-access-" + std::to_string(::getpid()) + ".db");
  }
  static storage::Database& migrated(storage::Database& db) {
    (void)storage::apply_migrations(db, LEADTIME_MIGRATIONS_DIR);
    return db;
  }
  static ServerConfig config_of(bool open_practice) {
    ServerConfig c = default_config();
    c.open_practice = open_practice;
    c.experimenter_token_file = "/srv/leadtime/experimenter.token";
    return c;
  }
  void TearDown() override {
    for (const char* suffix : {"", "-wal", "-shm"}) fs::remove(database_file().string() + suffix);
  }

  // A path of the route's pattern, {id} 7.
  static std::string path_of(const Route& r) {
    std::string p(r.pattern);
    if (const auto at = p.find("{id}"); at != std::string::npos) p.replace(at, 4, "7");
    return p;
  }
  // A malformed body: a handler past the rule answers 400 (or 404, 503) and makes nothing.
  ApiResponse call(const Route& r, std::string_view authorization, AppContext& app) {
    return answer_api(r.method, path_of(r), "", "[", authorization, app);
  }

  boost::asio::io_context ioc_;
  storage::Database db_{(fs::remove(database_file()), database_file().string())};
  storage::Database& ready_db_ = migrated(db_);
  storage::Recorder recorder_{database_file().string()};
  SystemClock clock_;
  std::array<std::byte, 32> secret_{};
  wire::LinkKey key_{secret_};
  ServerConfig config_ = config_of(false);
  ServerConfig practice_ = config_of(true);
  SessionRegistry sessions_{ioc_, config_, clock_, key_, recorder_, ready_db_};
  SessionRegistry practice_sessions_{ioc_, practice_, clock_, key_, recorder_, ready_db_};
  AppContext app_{config_, sessions_, recorder_, 1, experimenter_token, &ready_db_};
  AppContext practice_app_{practice_, practice_sessions_, recorder_, 1, experimenter_token, &ready_db_};
};

TEST_F(RouteAccess, EveryApiRouteWithARuleRefusesNoTokenAndAWrongOne) {
  int guarded = 0;
  for (const Route& r : server_routes().routes()) {
    if (!std::holds_alternative<ApiHandler>(r.handler)) continue;
    const ApiResponse none = call(r, "", app_);
    const ApiResponse wrong = call(r, "Bearer " + std::string(64, 'w'), app_);
    const ApiResponse right = call(r, "Bearer " + experimenter_token, app_);
    EXPECT_NE(right.status, http::status::unauthorized) << route_name(r);
    EXPECT_NE(right.status, http::status::forbidden) << route_name(r);
    if (r.who == Who::anyone) {
      EXPECT_NE(none.status, http::status::unauthorized) << route_name(r) << ": " << none.body.dump();
      EXPECT_NE(wrong.status, http::status::forbidden) << route_name(r);
      continue;
    }
    ++guarded;
    const std::string route = std::string(http::to_string(r.method)) + " " + path_of(r);
    EXPECT_EQ(none.status, http::status::unauthorized) << route_name(r);
    EXPECT_EQ(none.body["error"], r.who == Who::reader
                                      ? route +
                                            " reads study data: it needs the experimenter's token or an observer "
                                            "token, sent as 'Authorization: Bearer TOKEN'"
                                      : route +
                                            " needs the experimenter's token: send 'Authorization: Bearer TOKEN' (the "
                                            "server keeps it in its experimenter token file, docs/access.md)");
    // Where the server keeps the token is its own business.
    EXPECT_EQ(none.body.dump().find("/srv/leadtime"), std::string::npos) << route_name(r);
    EXPECT_EQ(wrong.status, http::status::forbidden) << route_name(r);
    EXPECT_EQ(wrong.body["error"], r.who == Who::experimenter_or_operator
                                       ? "the token is neither the experimenter's nor this session's join token"
                                   : r.who == Who::reader
                                       ? "the token is neither the experimenter's nor an observer token"
                                       : "the token is not the experimenter's")
        << route_name(r);
  }
  EXPECT_EQ(guarded, 46);
}

TEST_F(RouteAccess, AnOpenPracticeRoomOpensTheSessionsButNotTheStudyData) {
  int opened = 0;
  for (const Route& r : server_routes().routes()) {
    if (!std::holds_alternative<ApiHandler>(r.handler) || r.who == Who::anyone) continue;
    const ApiResponse none = call(r, "", practice_app_);
    if (r.who == Who::experimenter || r.who == Who::reader) {
      EXPECT_EQ(none.status, http::status::unauthorized) << route_name(r);
    } else {
      ++opened;
      EXPECT_NE(none.status, http::status::unauthorized) << route_name(r);
      EXPECT_NE(none.status, http::status::forbidden) << route_name(r);
    }
  }
  EXPECT_EQ(opened, 3);  // make and end sessions, ask for a throw
}

TEST_F(RouteAccess, RefusalsOfPathsAndMethodsComeBeforeTheRule) {
  const ApiResponse none = answer_api(http::verb::get, "/api/nope", "", "", "", app_);
  EXPECT_EQ(none.status, http::status::not_found);
  EXPECT_EQ(none.body["error"], "no route for GET /api/nope");
  const ApiResponse put = answer_api(http::verb::put, "/api/studies", "", "", "", app_);
  EXPECT_EQ(put.status, http::status::method_not_allowed);
  EXPECT_EQ(put.allow, "GET, POST");
  const ApiResponse bad_id = answer_api(http::verb::delete_, "/api/sessions/abc", "", "", "", app_);
  EXPECT_EQ(bad_id.status, http::status::not_found);
  EXPECT_EQ(bad_id.body["error"], "no session 'abc': ids are positive whole numbers");
  // Past the rule, the handler: this server has no studies.
  const ApiResponse studies = answer_api(http::verb::get, "/api/studies", "", "", "Bearer " + experimenter_token, app_);
  EXPECT_EQ(studies.status, http::status::service_unavailable);
  EXPECT_EQ(studies.body["error"], "studies are not available on this server");
}

TEST_F(RouteAccess, ABadBodyIsA400NamingItAndAQueryIsReadOnlyByItsHandler) {
  const ApiResponse body =
      answer_api(http::verb::post, "/api/sessions", "", "{\"name\": ", "Bearer " + experimenter_token, app_);
  EXPECT_EQ(body.status, http::status::bad_request);
  EXPECT_EQ(body.body["error"].get<std::string>().rfind("malformed JSON body: ", 0), 0u) << body.body.dump();
  const ApiResponse query =
      answer_api(http::verb::get, "/api/sessions/7/samples", "stream=%z", "", "Bearer " + experimenter_token, app_);
  EXPECT_EQ(query.status, http::status::not_found);  // no session 7: the query is not read
  EXPECT_EQ(query.body["error"], "no session 7");
}

TEST_F(RouteAccess, AWebSocketToNoActiveSessionIs404WhateverItsToken) {
  for (const char* path : {"/ws/sessions/7", "/ws/sessions/7/haptics"}) {
    for (const char* query : {"", "token=abc", "observe=1", "watch=abc"}) {
      NoHandoff connection;
      const auto refused = answer_upgrade(path, query, app_, connection);
      ASSERT_TRUE(refused.has_value()) << path;
      EXPECT_EQ(refused->status, http::status::not_found) << path << "?" << query;
      EXPECT_EQ(refused->body["error"], "no active session '7'");
    }
  }
  NoHandoff connection;
  const auto bad = answer_upgrade("/ws/sessions/x/haptics", "", app_, connection);
  ASSERT_TRUE(bad.has_value());
  EXPECT_EQ(bad->body["error"], "no active session 'x'");
  const auto replay = answer_upgrade("/ws/replay/trials/abc", "", app_, connection);
  ASSERT_TRUE(replay.has_value());
  EXPECT_EQ(replay->body["error"], "no replay of 'trials/abc': ids are positive whole numbers");
  // A replay reads the study data: a token first, then the handler.
  const auto unread = answer_upgrade("/ws/replay/trials/7", "", app_, connection);
  ASSERT_TRUE(unread.has_value());
  EXPECT_EQ(unread->status, http::status::unauthorized);
  EXPECT_EQ(
      unread->body["error"],
      "GET /ws/replay/trials/7 reads study data: it needs the experimenter's token or an observer token, given as "
      "?token=TOKEN");
  const auto none = answer_upgrade("/ws/nothing", "", app_, connection);
  ASSERT_TRUE(none.has_value());
  EXPECT_EQ(none->status, http::status::not_found);
  EXPECT_EQ(none->body["error"], "no WebSocket route /ws/nothing");
}

}  // namespace
}  // namespace leadtime::server
