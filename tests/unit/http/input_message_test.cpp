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
  EXPECT_NE(error_of(R"({"type":"throw"})").find("'type' must be \"input\" or \"arm_target\""), std::string::npos);
}

}  // namespace
}  // namespace leadtime::server
