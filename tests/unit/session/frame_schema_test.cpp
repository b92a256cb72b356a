#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <string>

#include "robot_agent/catching/catching_site.hpp"
#include "server/session/session.hpp"
#include "tests/subject/console_frames.hpp"
#include "server/world/scene_json.hpp"
#include "shared/protocol/console_frames_schema.hpp"
#include "shared/world/world_map.hpp"
#include "tests/support/catching_rig.hpp"
#include "tests/support/closed_loop.hpp"

// What a session writes for the console (snapshot_json, scene_json) against
// docs/console-frames.schema.json, on sessions of a virtual clock. The parts
// session.cpp adds at the socket (haptics) are checked on a running
// server by tests/api/console_frames.test.mjs.

namespace leadtime {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;

// The frame as Session::send_frame stamps it.
json stamped_frame(json snapshot, std::uint64_t seq) {
  snapshot["type"] = "state";
  snapshot["session_id"] = 7;
  snapshot["seq"] = seq;
  return snapshot;
}

// The first thing docs/console-frames.schema.json (and the two checks it
// leaves to its readers, as leadtime-subject makes them) refuses, or "".
std::string refusal_of(const json& frame, const char* def) {
  if (const auto v = console_wire::console_frames_schema().validate(frame, def)) return v->text();
  try {
    (void)subject::parse_console_frame(frame.dump());
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(SessionFrameSchema, EveryStateFrameOfADrivingSessionValidates) {
  testing::ClosedLoop loop;
  loop.start();
  int frames = 0;
  int link_down = 0;
  int with_truth = 0;
  int spinning = 0;
  int tick = 0;
  loop.run(6s, [&] {
    const auto t = loop.now;
    // Arcs, then turning on the spot.
    if (tick < 3000) {
      loop.input(0.6, 0.4);
    } else {
      (void)loop.session->on_input(
          t, server::OperatorInput{++loop.input_sequence, 0.0, {0.0, 0.0, drive::Command::Mode::spin, 0.8}, "script"});
    }
    if (tick++ % 17 != 0) return;
    const json frame = stamped_frame(
        server::snapshot_json(loop.session->snapshot(t), loop.session->receive_counters(), 0, 0), frames + 1);
    ASSERT_EQ(refusal_of(frame, "state_frame"), "") << frame.dump();
    ++frames;
    link_down += frame["link"]["state"] == "down";
    with_truth += frame.contains("debug_ground_truth");
    spinning += frame["command"]["mode"] == "spin";
  });
  EXPECT_EQ(frames, 353);
  EXPECT_GT(link_down, 0) << "the frames before the link came up";
  EXPECT_GT(with_truth, 300) << "a simulated robot reports its true pose";
  EXPECT_GT(spinning, 0);
}

TEST(SessionFrameSchema, EveryStateFrameOfACatchingSessionValidates) {
  const world::WorldMap map = world::load_world_map(std::string(LEADTIME_MAPS_DIR) + "/catching.map");
  testing::CatchingRig rig;
  rig.arm = models::place_arm(*map.arm);
  rig.start();
  rig.use_simulated_site(agent::simulated_catching_site(map,
                                                        std::string(LEADTIME_PATTERNS_DIR) + "/catching-window.throws",
                                                        std::string(LEADTIME_CALIBRATIONS_DIR) + "/sim_stereo.yml", 3));
  rig.run(2s);
  rig.session->room_as<server::CatchingRoom>()->set_assist_system(server::AssistSystem::C);
  // How many frames showed each part.
  std::map<std::string, int> seen;
  std::size_t longest = 0;
  int tick = 0;
  std::int64_t sequence = 0;
  const Eigen::Vector3d target(0.45, -0.1, 1.4);
  rig.run(8s, [&] {
    const auto t = rig.now;
    if (tick % 1500 == 0) (void)rig.session->request_throw(t);
    // The operator's target for a while after each throw, then the automatic arm.
    if (tick % 1500 > 200 && tick % 1500 < 600 && tick % 10 == 0)
      (void)rig.session->on_arm_target(t, {++sequence, static_cast<double>(tick), target, "synthetic"});
    if (tick++ % 17 != 0) return;
    const auto seq = static_cast<std::uint64_t>(++seen["frames"]);
    const json frame =
        stamped_frame(server::snapshot_json(rig.session->snapshot(t), rig.session->receive_counters(), 0, 0), seq);
    ASSERT_EQ(refusal_of(frame, "state_frame"), "") << frame.dump();
    const json& c = frame["catching"];
    for (const char* part : {"ball", "trajectory", "last_throw"}) seen[part] += !c[part].is_null();
    if (!c["trajectory"].is_null()) longest = std::max(longest, c["trajectory"].size());
    seen["operator_target"] += c["arm"]["mode"] == "operator_target" && c["arm"]["target_m"].is_array();
  });
  EXPECT_EQ(seen["frames"], 471);
  EXPECT_GT(seen["ball"], 20) << "the ball τv ahead";
  EXPECT_GT(seen["trajectory"], 20) << "its projected funnel";
  EXPECT_GT(longest, 20u);
  EXPECT_GT(seen["last_throw"], 100) << "the finished throws";
  EXPECT_GT(seen["operator_target"], 20) << "the operator's bounded target";
}

TEST(SessionFrameSchema, TheSceneOfEveryMapValidates) {
  int maps = 0;
  int with_arm = 0;
  for (const auto& entry : std::filesystem::directory_iterator(LEADTIME_MAPS_DIR)) {
    if (entry.path().extension() != ".map") continue;
    const world::WorldMap map = world::load_world_map(entry.path().string());
    const json scene = server::scene_json(map, 0.25);
    EXPECT_EQ(refusal_of(scene, "scene_frame"), "") << entry.path();
    ++maps;
    with_arm += scene["arm"].is_object();
  }
  EXPECT_EQ(maps, 3);
  EXPECT_EQ(with_arm, 1);
}

}  // namespace
}  // namespace leadtime
