#include "server/http/input_message.hpp"

#include <gtest/gtest.h>

namespace leadtime::server {
namespace {

std::string error_of(std::string_view text) {
  const auto r = parse_input_message(text);
  return std::holds_alternative<std::string>(r) ? std::get<std::string>(r) : "";
}

TEST(InputMessage, AcceptsAWellFormedInput) {
  const auto r = parse_input_message(
      R"({"type":"input","seq":7,"client_time_ms":1234.5,"speed_mps":0.8,"curvature_per_m":-0.5,"source":"pad"})");
  ASSERT_TRUE(std::holds_alternative<OperatorInput>(r)) << std::get<std::string>(r);
  const auto& in = std::get<OperatorInput>(r);
  EXPECT_EQ(in.sequence, 7);
  EXPECT_DOUBLE_EQ(in.client_time_ms, 1234.5);
  EXPECT_DOUBLE_EQ(in.command.speed_mps, 0.8);
  EXPECT_DOUBLE_EQ(in.command.curvature_per_m, -0.5);
  EXPECT_EQ(in.source, "pad");
}

TEST(InputMessage, NamesTheFieldAtFault) {
  EXPECT_NE(error_of(R"({"type":"input","seq":1,"speed_mps":"fast","curvature_per_m":0})").find("'speed_mps'"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"type":"input","seq":1,"speed_mps":0})").find("'curvature_per_m' is required"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"type":"input","seq":-1,"speed_mps":0,"curvature_per_m":0})").find("'seq'"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"type":"input","seq":1.5,"speed_mps":0,"curvature_per_m":0})").find("'seq'"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"type":"hello"})").find("'type'"), std::string::npos);
  EXPECT_NE(error_of(R"({"type":"input","seq":1,"speed_mps":0,"curvature_per_m":0,"turbo":true})")
                .find("unknown field 'turbo'"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"type":"input","seq":1,"speed_mps":0,"curvature_per_m":0,"source":"mind"})")
                .find("'source'"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"type":"input","seq":1,"speed_mps":1e300,"curvature_per_m":0})").find("'speed_mps'"),
            std::string::npos);
  EXPECT_NE(error_of("[1,2]").find("object"), std::string::npos);
  EXPECT_NE(error_of("{not json").find("malformed JSON"), std::string::npos);
  EXPECT_NE(error_of("").find("malformed JSON"), std::string::npos);
}

TEST(InputMessage, AcceptsAnArmTarget) {
  const auto r = parse_input_message(
      R"({"type":"arm_target","seq":8,"client_time_ms":1240.0,"base_m":[0.5,-0.1,1.3],"source":"pad"})");
  ASSERT_TRUE(std::holds_alternative<ArmTargetInput>(r)) << std::get<std::string>(r);
  const auto& in = std::get<ArmTargetInput>(r);
  EXPECT_EQ(in.sequence, 8);
  EXPECT_DOUBLE_EQ(in.client_time_ms, 1240.0);
  EXPECT_EQ(in.base_m, Eigen::Vector3d(0.5, -0.1, 1.3));
  EXPECT_EQ(in.source, "pad");
}

TEST(InputMessage, AnArmTargetNamesItsFieldAtFault) {
  const auto bad = [](const char* base) {
    return error_of(std::string(R"({"type":"arm_target","seq":1,"base_m":)") + base + "}");
  };
  EXPECT_NE(error_of(R"({"type":"arm_target","seq":1})").find("'base_m' is required"), std::string::npos);
  EXPECT_NE(bad("[0.5,0.1]").find("'base_m' must be an array of 3 numbers"), std::string::npos);
  EXPECT_NE(bad("[0.5,0.1,1,2]").find("'base_m' must be an array of 3 numbers"), std::string::npos);
  EXPECT_NE(bad(R"([0.5,"up",1])").find("'base_m'"), std::string::npos);
  EXPECT_NE(bad(R"({"x":1})").find("'base_m'"), std::string::npos);
  // A number no double holds is refused by the JSON parser itself.
  EXPECT_NE(bad("[0.5,0.1,1e400]").find("number overflow"), std::string::npos);
  EXPECT_NE(bad("[0.5,0.1,1000]").find("'base_m' must hold finite numbers"), std::string::npos);
  EXPECT_NE(bad(R"([0.5,0.1,1],"speed_mps":1)").find("unknown field 'speed_mps'"), std::string::npos);
  EXPECT_NE(error_of(R"({"type":"arm_target","base_m":[0,0,1]})").find("'seq'"), std::string::npos);
  EXPECT_NE(
      error_of(R"({"type":"throw"})").find("'type' must be \"input\", \"arm_target\", \"client_info\" or \"ready\""),
      std::string::npos);
}

TEST(InputMessage, AcceptsTheOperatorsReadyAndNothingWithIt) {
  EXPECT_TRUE(std::holds_alternative<ReadyMessage>(parse_input_message(R"({"type":"ready"})")));
  EXPECT_NE(error_of(R"({"type":"ready","now":true})").find("unknown field 'now'"), std::string::npos);
}

TEST(InputMessage, AcceptsClientInfoInEveryStereoMode) {
  for (const auto mode : stereo_modes) {
    const std::string text = std::string(R"({"type":"client_info","stereo_mode":")") + std::string(mode) +
                             R"(","client":"console","version":"0.1.0"})";
    const auto r = parse_input_message(text);
    ASSERT_TRUE(std::holds_alternative<ClientInfo>(r)) << text << ": " << std::get<std::string>(r);
    const auto& info = std::get<ClientInfo>(r);
    EXPECT_EQ(info.stereo_mode, mode);
    EXPECT_EQ(info.client, "console");
    EXPECT_EQ(info.version, "0.1.0");
  }
  EXPECT_EQ(stereo_modes.size(), 6u);
}

TEST(InputMessage, ClientInfoNamesEveryBadField) {
  const auto info = [](const std::string& fields) { return error_of(R"({"type":"client_info",)" + fields + "}"); };
  const std::string ok_rest = R"("client":"console","version":"0.1.0")";
  EXPECT_NE(info(ok_rest).find("'stereo_mode' is required"), std::string::npos) << info(ok_rest);
  EXPECT_NE(info(R"("stereo_mode":"3d",)" + ok_rest).find("'stereo_mode' must be one of mono, anaglyph"),
            std::string::npos);
  EXPECT_NE(info(R"("stereo_mode":1,)" + ok_rest).find("'stereo_mode'"), std::string::npos);
  EXPECT_NE(info(R"("stereo_mode":"Mono",)" + ok_rest).find("'stereo_mode'"), std::string::npos);
  EXPECT_NE(info(R"("stereo_mode":"mono","version":"0.1.0")").find("'client' is required"), std::string::npos);
  EXPECT_NE(info(R"("stereo_mode":"mono","client":"my console","version":"0.1.0")").find("'client' must be"),
            std::string::npos);
  EXPECT_NE(info(R"("stereo_mode":"mono","client":"","version":"0.1.0")").find("'client'"), std::string::npos);
  EXPECT_NE(info(R"("stereo_mode":"mono","client":"console")").find("'version' is required"), std::string::npos);
  EXPECT_NE(info(R"("stereo_mode":"mono","client":"console","version":7)").find("'version'"), std::string::npos);
  EXPECT_NE(info(R"("stereo_mode":"mono","client":"console","version":")" + std::string(33, '1') + "\"")
                .find("'version'"),
            std::string::npos);
  EXPECT_NE(info(R"("stereo_mode":"mono",)" + ok_rest + R"(,"seq":1)").find("unknown field 'seq'"),
            std::string::npos);
}

}  // namespace
}  // namespace leadtime::server
