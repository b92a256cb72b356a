#include "tests/subject/console_frames.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "server/http/input_message.hpp"
#include "server/world/scene_json.hpp"
#include "shared/core/error.hpp"
#include "shared/models/arm_controller.hpp"
#include "shared/protocol/console_frames_schema.hpp"
#include "shared/world/world_map.hpp"

namespace leadtime::subject {
namespace {

using nlohmann::json;

std::string error_of(const std::string& text) {
  try {
    (void)parse_console_frame(text);
  } catch (const Error& e) {
    return e.what();
  }
  return "(accepted)";
}

// The least a state frame holds (docs/console-frames.schema.json): a driving frame.
json driving_state() {
  return {{"type", "state"},
          {"session_id", 1},
          {"seq", 1},
          {"robot", {{"x_m", 0}, {"y_m", 0}, {"heading_rad", 0}, {"speed_mps", 0}, {"turn_rate_radps", 0}}},
          {"command", {{"speed_mps", 0}, {"curvature_per_m", 0}}},
          {"link", {{"state", "up"}}}};
}

json catching_state() {
  json trajectory = json::array();
  for (int k = 0; k < 5; ++k)
    trajectory.push_back({{"t_s", 0.1 * k},
                          {"centre_m", {3.0 - k, 0.1, 1.4}},
                          {"direction", {-1, 0, 0}},
                          {"ellipse", {{"semi_axes_m", {0.02, 0.03}}, {"axis_a", {0, 1, 0}}, {"axis_b", {0, 0, 1}}}}});
  json j = driving_state();
  j["catching"] = {
      {"arm", {{"joints_rad", {0, 0, 0, 0, 0, 0}}, {"assisted", false}}},
      {"informed", true},
      {"ball",
       {{"position_m", {3.0, 0.1, 1.4}}, {"velocity_mps", {-7, 0, 1}}, {"in_flight", true}, {"throw_number", 4}}},
      {"trajectory", trajectory},
      {"last_throw", {{"throw_number", 3}, {"caught", false}, {"closest_m", 0.12}}}};
  j["trial"] = {{"state", "running"}, {"number", 2}};
  return j;
}

world::WorldMap catching_map() {
  return world::load_world_map(std::string(LEADTIME_MAPS_DIR) + "/catching.map");
}

TEST(ConsoleFrames, TheScenesHomeIsTheCanAtHomeAsTheServersArmModelHasIt) {
  const world::WorldMap map = catching_map();
  ASSERT_TRUE(map.arm);
  const ConsoleFrame f = parse_console_frame(server::scene_json(map, 0.25).dump());
  const auto* scene = std::get_if<SceneFrame>(&f);
  ASSERT_NE(scene, nullptr);
  ASSERT_TRUE(scene->has_arm);
  const models::ArmPlacement arm = models::place_arm(*map.arm);
  const models::CanPose home = models::can_pose(arm, arm.arm->home_rad);
  EXPECT_LT((scene->home_rim_m - home.rim_centre_m).norm(), 1e-9);
  EXPECT_LT((scene->home_base_m - (home.rim_centre_m - arm.arm->can_depth_m * home.axis)).norm(), 1e-9);
}

TEST(ConsoleFrames, ReadsTheCatchingPartsOfAStateFrame) {
  const ConsoleFrame f = parse_console_frame(catching_state().dump());
  const auto& s = std::get<StateFrame>(f);
  ASSERT_TRUE(s.catching);
  ASSERT_TRUE(s.ball);
  EXPECT_EQ(s.ball->position_m, Eigen::Vector3d(3.0, 0.1, 1.4));
  EXPECT_TRUE(s.ball->in_flight);
  EXPECT_EQ(s.ball->throw_number, 4u);
  ASSERT_EQ(s.trajectory.size(), 5u);
  EXPECT_DOUBLE_EQ(s.trajectory[4].t_s, 0.4);
  EXPECT_EQ(s.trajectory[4].centre_m, Eigen::Vector3d(-1.0, 0.1, 1.4));
  EXPECT_EQ(s.last_throw, 3u);
  EXPECT_EQ(s.trial_state, "running");
  const intent::ConsoleView v = view_of(s, 12.5);
  EXPECT_DOUBLE_EQ(v.time_s, 12.5);
  EXPECT_EQ(v.trajectory.size(), 5u);
  // No ball, no trajectory, no throw yet: present and null.
  json empty = catching_state();
  empty["catching"]["ball"] = nullptr;
  empty["catching"]["trajectory"] = nullptr;
  empty["catching"]["last_throw"] = nullptr;
  const ConsoleFrame empty_frame = parse_console_frame(empty.dump());
  const auto& e = std::get<StateFrame>(empty_frame);
  EXPECT_FALSE(e.ball);
  EXPECT_TRUE(e.trajectory.empty());
  EXPECT_FALSE(e.last_throw);
  // A driving frame has no catching part.
  EXPECT_FALSE(std::get<StateFrame>(parse_console_frame(driving_state().dump())).catching);
  EXPECT_EQ(std::get<RoleFrame>(parse_console_frame(R"({"type":"role","role":"observer"})")).role, "observer");
  EXPECT_EQ(std::get<ErrorFrame>(parse_console_frame(R"({"type":"error","message":"no"})")).message, "no");
}

TEST(ConsoleFrames, ABadFrameIsRefusedNamingItsField) {
  const auto with = [](const json::json_pointer& at, const json& value) {
    json j = catching_state();
    j[at] = value;
    return error_of(j.dump());
  };
  const auto without = [](const std::string& key) {
    json j = catching_state();
    j["catching"].erase(key);
    return error_of(j.dump());
  };
  EXPECT_NE(with(json::json_pointer("/catching/ball/position_m/1"), "x").find("catching.ball.position_m[1] must be a number"),
            std::string::npos);
  EXPECT_NE(with(json::json_pointer("/catching/ball/position_m"), json::array({1, 2})).find("catching.ball.position_m must be an array of 3"),
            std::string::npos);
  EXPECT_NE(with(json::json_pointer("/catching/ball/position_m/0"), 1e9).find("catching.ball.position_m[0] must be finite"),
            std::string::npos);
  EXPECT_NE(with(json::json_pointer("/catching/ball/in_flight"), 1).find("catching.ball.in_flight must be true or false"),
            std::string::npos);
  EXPECT_NE(with(json::json_pointer("/catching/ball/throw_number"), -1).find("catching.ball.throw_number must be a whole number"),
            std::string::npos);
  EXPECT_NE(with(json::json_pointer("/catching/trajectory/3/t_s"), 0.05).find("catching.trajectory[3].t_s must be ≥ 0 and later"),
            std::string::npos);
  EXPECT_NE(with(json::json_pointer("/catching/trajectory/2/centre_m"), nullptr).find("catching.trajectory[2].centre_m must be an array"),
            std::string::npos);
  EXPECT_NE(with(json::json_pointer("/catching/last_throw/throw_number"), 2.5).find("catching.last_throw.throw_number"),
            std::string::npos);
  EXPECT_NE(with(json::json_pointer("/trial/state"), 3).find("trial.state must be a string"), std::string::npos);
  EXPECT_NE(without("ball").find("state frame: catching.ball is required"), std::string::npos);
  EXPECT_NE(without("trajectory").find("catching.trajectory is required"), std::string::npos);
  EXPECT_NE(without("last_throw").find("catching.last_throw is required"), std::string::npos);
  EXPECT_NE(error_of("{not json").find("not JSON"), std::string::npos);
  EXPECT_NE(error_of("[1]").find("must be a JSON object"), std::string::npos);
  EXPECT_NE(error_of(R"({"type":7})").find("'type' must be a string"), std::string::npos);
  // A scene whose arm is half there.
  json scene = server::scene_json(catching_map(), 0.25);
  scene["arm"]["base"].erase("heading_rad");
  EXPECT_NE(error_of(scene.dump()).find("scene frame: arm.base.heading_rad is required"), std::string::npos);
}

// Checks no schema keyword can make, and the schema's own refusals, in the subject's words.
TEST(ConsoleFrames, TheSchemaAndTheChecksItLeavesRefuseWholeFrames) {
  const auto with = [](const json::json_pointer& at, const json& value) {
    json j = catching_state();
    j[at] = value;
    return error_of(j.dump());
  };
  EXPECT_EQ(with(json::json_pointer("/catching/trajectory/1/direction"), json::array({1, 1, 0})),
            "state frame: catching.trajectory[1].direction must be a unit vector");
  EXPECT_EQ(with(json::json_pointer("/catching/trajectory/4/ellipse/axis_b"), json::array({0, 0, 0.9})),
            "state frame: catching.trajectory[4].ellipse.axis_b must be a unit vector");
  EXPECT_EQ(with(json::json_pointer("/catching/trajectory/0/t_s"), -0.1),
            "state frame: catching.trajectory[0].t_s must be finite, from 0 to 60");
  EXPECT_EQ(with(json::json_pointer("/catching/arm/mode"), "manual"),
            R"(state frame: catching.arm.mode must be one of "automatic", "operator_target", "home")");
  EXPECT_EQ(with(json::json_pointer("/link/state"), "sideways"),
            R"(state frame: link.state must be one of "up", "down")");
  EXPECT_EQ(error_of(R"({"type":"role","role":"admin"})"), R"(role frame: role must be one of "operator", "observer")");
  EXPECT_EQ(error_of(R"({"type":"error","message":5})"), "error frame: message must be a string");
  EXPECT_EQ(std::get<ErrorFrame>(parse_console_frame(R"({"type":"error"})")).message, "(no message)");
  EXPECT_EQ(std::get<OtherFrame>(parse_console_frame(R"({"type":"weather"})")).type, "weather");
}

TEST(ConsoleFrames, TheTargetFrameItSendsIsOneTheSchemaTakes) {
  const JsonSchema& schema = console_wire::console_frames_schema();
  int checked = 0;
  for (const std::int64_t seq : {0LL, 17LL, 9'007'199'254'740'991LL}) {
    for (const Eigen::Vector3d& base : {Eigen::Vector3d(0.21, -0.05, 1.3), Eigen::Vector3d(-99.5, 99.5, 0.0)}) {
      const auto v = schema.validate(json::parse(arm_target_frame(seq, 1234.5, base)), "arm_target_frame");
      EXPECT_FALSE(v) << v->text();
      ++checked;
    }
  }
  EXPECT_EQ(checked, 6);
  // Beyond any room, as the server refuses it too.
  const auto far =
      schema.validate(json::parse(arm_target_frame(1, 0.0, Eigen::Vector3d(0.0, 0.0, 150.0))), "arm_target_frame");
  ASSERT_TRUE(far);
  EXPECT_EQ(far->path, "base_m[2]");
}

TEST(ConsoleFrames, TheTargetFrameIsOneTheServerTakesAsSynthetic) {
  const std::string frame = arm_target_frame(17, 1234.5, Eigen::Vector3d(0.21, -0.05, 1.3));
  const auto parsed = server::parse_input_message(frame);
  ASSERT_TRUE(std::holds_alternative<server::ArmTargetInput>(parsed)) << std::get<std::string>(parsed);
  const auto& in = std::get<server::ArmTargetInput>(parsed);
  EXPECT_EQ(in.sequence, 17);
  EXPECT_DOUBLE_EQ(in.client_time_ms, 1234.5);
  EXPECT_LT((in.base_m - Eigen::Vector3d(0.21, -0.05, 1.3)).norm(), 1e-6);
  EXPECT_EQ(in.source, "synthetic");
}

}  // namespace
}  // namespace leadtime::subject
