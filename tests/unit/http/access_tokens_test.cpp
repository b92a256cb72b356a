#include "server/http/access_tokens.hpp"

#include <gtest/gtest.h>

#include <string>

#include "server/config/config_digest.hpp"
#include "server/config/server_config.hpp"
#include "server/http/access.hpp"
#include "server/http/route_replies.hpp"
#include "server/storage/database.hpp"
#include "server/storage/migrations.hpp"

namespace leadtime::server {
namespace {

class ObserverTokens : public ::testing::Test {
 protected:
  ObserverTokens() { (void)storage::apply_migrations(db_, LEADTIME_MIGRATIONS_DIR); }
  std::int64_t rows(const std::string& sql) {
    storage::Statement q(db_, sql);
    return q.step() ? q.column_int(0) : -1;
  }
  storage::Database db_{":memory:"};
  AccessTokens tokens_{db_};
};

TEST_F(ObserverTokens, AreKeptHashedAndAdmitUntilRevoked) {
  const AccessTokens::Made made = tokens_.make_observer("the ethics board", std::nullopt);
  EXPECT_EQ(made.token.size(), 64u);
  EXPECT_EQ(made.row.label, "the ethics board");
  EXPECT_FALSE(made.row.expires_at.has_value());
  EXPECT_EQ(rows("SELECT count(*) FROM observer_tokens WHERE token_sha256 = '" + sha256_hex(made.token) + "'"), 1);
  EXPECT_EQ(rows("SELECT count(*) FROM observer_tokens WHERE token_sha256 = '" + made.token + "' OR label = '" +
                 made.token + "'"),
            0);
  EXPECT_EQ(tokens_.check_observer(made.token).verdict, TokenVerdict::valid);
  EXPECT_EQ(tokens_.check_observer(std::string(64, 'a')).verdict, TokenVerdict::unknown);
  const auto revoked = tokens_.revoke_observer(made.row.id);
  ASSERT_TRUE(revoked.has_value());
  ASSERT_TRUE(revoked->revoked_at.has_value());
  EXPECT_EQ(tokens_.check_observer(made.token).verdict, TokenVerdict::revoked);
  // A second revocation keeps the first one's time; no token, nothing.
  EXPECT_EQ(tokens_.revoke_observer(made.row.id)->revoked_at, revoked->revoked_at);
  EXPECT_FALSE(tokens_.revoke_observer(99).has_value());
  EXPECT_EQ(observer_token_json(*revoked)["state"], "revoked");
}

TEST_F(ObserverTokens, ExpireAtTheirTime) {
  const AccessTokens::Made made = tokens_.make_observer("for a day", std::chrono::hours(24));
  ASSERT_TRUE(made.row.expires_at.has_value());
  EXPECT_GT(*made.row.expires_at, made.row.created_at);
  EXPECT_EQ(tokens_.check_observer(made.token).verdict, TokenVerdict::valid);
  db_.exec("UPDATE observer_tokens SET expires_at = '2000-01-01T00:00:00.000Z'");
  EXPECT_EQ(tokens_.check_observer(made.token).verdict, TokenVerdict::expired);
  EXPECT_EQ(observer_token_json(tokens_.observers().at(0))["state"], "expired");
}

TEST_F(ObserverTokens, ALabelAndALifetimeAreChecked) {
  EXPECT_THROW((void)tokens_.make_observer("", std::nullopt), Refusal);
  EXPECT_THROW((void)tokens_.make_observer(std::string(101, 'x'), std::nullopt), Refusal);
  EXPECT_THROW((void)tokens_.make_observer("x", std::chrono::seconds(0)), Refusal);
  EXPECT_THROW((void)tokens_.make_observer("x", AccessTokens::max_lifetime + std::chrono::seconds(1)), Refusal);
  EXPECT_EQ(rows("SELECT count(*) FROM observer_tokens"), 0);
}

TEST_F(ObserverTokens, AWatchLinkIsASessionsOwnAndANewOneRevokesTheOld) {
  EXPECT_EQ(tokens_.check_watch(3, "x"), TokenVerdict::unknown);
  const std::string first = tokens_.make_watch(3);
  EXPECT_EQ(tokens_.check_watch(3, first), TokenVerdict::valid);
  EXPECT_EQ(tokens_.check_watch(4, first), TokenVerdict::unknown);
  const std::string second = tokens_.make_watch(3);
  EXPECT_NE(first, second);
  EXPECT_EQ(tokens_.check_watch(3, first), TokenVerdict::revoked);
  EXPECT_EQ(tokens_.watch_token(3).value_or(""), second);
  EXPECT_TRUE(tokens_.revoke_watch(3));
  EXPECT_FALSE(tokens_.revoke_watch(3));
  EXPECT_EQ(tokens_.check_watch(3, second), TokenVerdict::revoked);
  EXPECT_FALSE(tokens_.watch_token(3).has_value());
}

TEST_F(ObserverTokens, RefusalsAreCountedByReason) {
  tokens_.count(AccessRefusal::revoked);
  tokens_.count(AccessRefusal::revoked);
  tokens_.count(AccessRefusal::read_only);
  EXPECT_EQ(tokens_.refusals_json(),
            (nlohmann::json{{"no_token", 0}, {"wrong_token", 0}, {"revoked", 2}, {"expired", 0}, {"read_only", 1}}));
}

TEST(ServerPaths, AreLeftOutOfMessages) {
  ServerConfig c = default_config();
  c.db_path = "/srv/lab/leadtime.db";
  c.experimenter_token_file = "/srv/lab/experimenter.token";
  c.web_root = "/opt/leadtime/web/dist";
  EXPECT_EQ(without_server_paths("database '/srv/lab/leadtime.db': disk I/O error", c),
            "database '<database>': disk I/O error");
  EXPECT_EQ(
      without_server_paths("in /srv/lab/experimenter.token, /srv/lab/exports/x.zip or /opt/leadtime/web/dist/a", c),
      "in <experimenter token file>, <exports folder>/x.zip or <console folder>/a");
  EXPECT_EQ(without_server_paths("no route for GET /api/studies", c), "no route for GET /api/studies");
}

}  // namespace
}  // namespace leadtime::server
