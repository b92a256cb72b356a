#include "tests/subject/console_frames.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "server/http/input_message.hpp"
#include "server/world/scene_json.hpp"
#include "shared/core/error.hpp"
#include "shared/models/arm_controller.hpp"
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

json catching_state() {
  json trajectory = json::array();
  for (int k = 0; k < 5; ++k)
    trajectory.push_back({{"t_s", 0.1 * k}, {"centre_m", {3.0 - k, 0.1, 1.4}}, {"direction", {-1, 0, 0}}});
  return {{"type", "state"},
          {"catching",
           {{"arm", {{"joints_rad", {0, 0, 0, 0, 0, 0}}}},
            {"ball", {{"position_m", {3.0, 0.1, 1.4}}, {"velocity_mps", {-7, 0, 1}}, {"in_flight", true}, {"throw_number", 4}}},
            {"trajectory", trajectory},
            {"last_throw", {{"throw_number", 3}, {"caught", false}, {"closest_m", 0.12}}}}},
          {"trial", {{"state", "running"}, {"number", 2}}}};
}

TEST(ConsoleFrames, TheScenesHomeIsTheCanAtHomeAsTheServersArmModelHasIt) {
  const world::WorldMap map = world::load_world_map(std::string(LEADTIME_MAPS_DIR) + "/catching.map");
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
  EXPECT_FALSE(std::get<StateFrame>(parse_console_frame(R"({"type":"state","robot":{}})")).catching);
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
  json scene = {{"type", "scene"}, {"arm", {{"base", {{"x_m", 0}, {"y_m", 0}, {"z_m", 0.75}}}}}};
  EXPECT_NE(error_of(scene.dump()).find("scene frame: arm.base.heading_rad is required"), std::string::npos);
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
