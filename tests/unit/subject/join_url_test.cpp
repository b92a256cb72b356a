#include "tests/subject/join_url.hpp"

#include <gtest/gtest.h>

#include "shared/core/error.hpp"

namespace leadtime::subject {
namespace {

TEST(JoinUrl, ReadsTheServerTheSessionAndTheToken) {
  const JoinLink link = parse_join_url("http://127.0.0.1:43121/?session=12&token=ab12-CD_3");
  EXPECT_EQ(link.server.host, "127.0.0.1");
  EXPECT_EQ(link.server.port, 43121);
  EXPECT_EQ(link.session_id, 12U);
  EXPECT_EQ(link.join_token, "ab12-CD_3");
}

TEST(JoinUrl, TakesLocalhostAnIpv6HostAndNoPort) {
  EXPECT_EQ(parse_join_url("http://localhost:8080/?token=t&session=3").server.host, "127.0.0.1");
  const JoinLink v6 = parse_join_url("http://[::1]:9000/?session=3&token=t");
  EXPECT_EQ(v6.server.port, 9000);
  EXPECT_EQ(parse_join_url("http://10.0.0.2?session=1&token=t").server.port, 80);
}

TEST(JoinUrl, NamesWhatIsWrong) {
  const auto message = [](const char* url) {
    try {
      (void)parse_join_url(url);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(message("https://127.0.0.1:1/?session=1&token=t").find("must start with http://"), std::string::npos);
  EXPECT_NE(message("http://127.0.0.1:1/?session=0&token=t").find("session must be a positive"), std::string::npos);
  EXPECT_NE(message("http://127.0.0.1:1/?session=x&token=t").find("session must be a positive"), std::string::npos);
  EXPECT_NE(message("http://127.0.0.1:1/?session=4").find("has no token"), std::string::npos);
  EXPECT_NE(message("http://127.0.0.1:1/?token=t").find("has no session"), std::string::npos);
  EXPECT_NE(message("http://127.0.0.1:1/?session=4&watch=w").find("watch link"), std::string::npos);
  EXPECT_NE(message("http://127.0.0.1:1/?session=4&token=a%20b").find("token:"), std::string::npos);
  EXPECT_NE(message("http://127.0.0.1:1/experimenter.html?session=4&token=t").find("not the console's /"),
            std::string::npos);
  EXPECT_NE(message("http://127.0.0.1:99999/?session=4&token=t").find("--join-url"), std::string::npos);
  EXPECT_NE(message("http://robot.lab:80/?session=4&token=t").find("--join-url"), std::string::npos);
}

}  // namespace
}  // namespace leadtime::subject
