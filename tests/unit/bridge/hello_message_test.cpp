#include "web/bridge/hello_message.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "shared/core/error.hpp"

namespace leadtime::bridge {
namespace {

TEST(BridgeHello, SaysWhatTheDeviceIs) {
  DeviceInfo info;
  info.backend = "joystick";
  info.model = "Xbox Wireless Controller";
  info.workspace.min_m = {-0.1, -0.05, -0.02};
  info.workspace.max_m = {0.1, 0.05, 0.02};
  const auto j = nlohmann::json::parse(make_hello(info, 4.5, 1000.0));
  EXPECT_EQ(j.size(), 6u) << "the server refuses unknown fields: " << j.dump();
  EXPECT_EQ(j["type"], "hello");
  EXPECT_EQ(j["device"], "joystick");
  EXPECT_EQ(j["name"], "Xbox Wireless Controller");
  EXPECT_EQ(j["force_limit_n"], 4.5);
  EXPECT_EQ(j["rate_hz"], 1000.0);
  EXPECT_EQ(j["workspace_m"]["x"], nlohmann::json({-0.1, 0.1}));
  EXPECT_EQ(j["workspace_m"]["y"], nlohmann::json({-0.05, 0.05}));
  EXPECT_EQ(j["workspace_m"]["z"], nlohmann::json({-0.02, 0.02}));
}

TEST(BridgeHello, ANameThatIsNotUtf8StillMakesValidJson) {
  DeviceInfo info;
  info.backend = "sim";
  info.model = "pad \xff\xfe";
  const auto j = nlohmann::json::parse(make_hello(info, 1.0, 500.0));
  EXPECT_EQ(j["name"].get<std::string>().substr(0, 4), "pad ");
}

TEST(BridgeHello, ReadsTheServersAnswers) {
  const ServerText w = parse_server_text(R"({"type":"welcome","session_id":12,"mode":"driving"})");
  ASSERT_TRUE(std::holds_alternative<Welcome>(w));
  EXPECT_EQ(std::get<Welcome>(w).session_id, 12u);
  EXPECT_EQ(std::get<Welcome>(w).mode, "driving");
  const ServerText e = parse_server_text(R"({"type":"error","error":"another bridge drives this session"})");
  ASSERT_TRUE(std::holds_alternative<ServerError>(e));
  EXPECT_EQ(std::get<ServerError>(e).reason, "another bridge drives this session");
}

TEST(BridgeHello, RefusesWhatIsNeither) {
  EXPECT_THROW((void)parse_server_text("not json"), Error);
  EXPECT_THROW((void)parse_server_text("[1,2]"), Error);
  EXPECT_THROW((void)parse_server_text(R"({"session_id":1})"), Error);
  EXPECT_THROW((void)parse_server_text(R"({"type":"welcome","session_id":"1"})"), Error);
  EXPECT_THROW((void)parse_server_text(R"({"type":"welcome","session_id":-1})"), Error);
  EXPECT_THROW((void)parse_server_text(R"({"type":"snapshot"})"), Error);
}

}  // namespace
}  // namespace leadtime::bridge
