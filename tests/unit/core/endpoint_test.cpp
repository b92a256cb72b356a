#include "shared/core/endpoint.hpp"

#include <gtest/gtest.h>

#include "shared/core/error.hpp"

namespace leadtime {
namespace {

TEST(Endpoint, ParsesIpv4AndBracketedIpv6) {
  const Endpoint a = parse_endpoint("127.0.0.1:7100", "--agent");
  EXPECT_EQ(a.host, "127.0.0.1");
  EXPECT_EQ(a.port, 7100);
  const Endpoint b = parse_endpoint("[::1]:9", "--agent");
  EXPECT_EQ(b.host, "::1");
  EXPECT_EQ(b.port, 9);
  EXPECT_EQ(b.to_string(), "[::1]:9");
  EXPECT_EQ(parse_endpoint("[0:0::1]:9", "--agent").host, "::1");
}

TEST(Endpoint, RefusesBadInputNamingTheFlag) {
  for (const char* bad : {"", "127.0.0.1", "127.0.0.1:", ":80", "localhost:80", "1.2.3.4:70000", "1.2.3.4:x1",
                          "1.2.3.4:0"}) {
    try {
      (void)parse_endpoint(bad, "--agent");
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("--agent"), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(parse_endpoint("1.2.3.4:0", "--listen", true).port, 0);
}

}  // namespace
}  // namespace leadtime
