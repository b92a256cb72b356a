#include "server/http/query.hpp"

#include <gtest/gtest.h>

#include "server/http/route_replies.hpp"

namespace leadtime::server {
namespace {

TEST(Query, NamesAndValuesArePercentDecoded) {
  const Query q("subject=R%201&system=A+B&code=%c3%a9&empty=&bare&&last=%2B");
  EXPECT_EQ(q.value("subject").value_or("-"), "R 1");
  EXPECT_EQ(q.value("system").value_or("-"), "A B");
  EXPECT_EQ(q.value("code").value_or("-"), "\xc3\xa9");
  EXPECT_EQ(q.value("empty").value_or("-"), "");
  EXPECT_EQ(q.value("bare").value_or("-"), "");
  EXPECT_EQ(q.value("last").value_or("-"), "+");
  EXPECT_FALSE(q.value("none").has_value());
  // The empty pair between "bare" and "last" is no parameter.
  ASSERT_EQ(q.parameters().size(), 6u);
  EXPECT_EQ(q.parameters()[5].name, "last");
  EXPECT_EQ(Query("st%72eam=odometry").value("stream").value_or("-"), "odometry");
}

TEST(Query, TheFirstOfTwoParametersOfOneNameCounts) {
  EXPECT_EQ(Query("a=1&a=2").value("a").value_or("-"), "1");
}

TEST(Query, AMalformedEscapeIsRefusedNamingItsParameterOnlyWhenRead) {
  const Query q("subject=%zz&stream=odometry&tail=%4");
  EXPECT_EQ(q.value("stream").value_or("-"), "odometry");
  for (const char* name : {"subject", "tail"}) {
    try {
      (void)q.value(name);
      FAIL() << name << "'s malformed escape was taken";
    } catch (const Refusal& e) {
      EXPECT_EQ(e.status(), boost::beast::http::status::bad_request);
      EXPECT_EQ(std::string(e.what()), "query parameter '" + std::string(name) + "' has a malformed %-escape");
    }
  }
  EXPECT_THROW((void)Query::value_of(q.parameters()[0]), Refusal);
  EXPECT_EQ(Query::value_of(q.parameters()[1]), "odometry");
}

TEST(Query, OfATargetIsWhatFollowsTheQuestionMark) {
  EXPECT_EQ(Query::of_target("/api/x?limit=5").value("limit").value_or("-"), "5");
  EXPECT_TRUE(Query::of_target("/api/x").parameters().empty());
  EXPECT_TRUE(Query::of_target("/api/x?").parameters().empty());
}

}  // namespace
}  // namespace leadtime::server
