#include "shared/protocol/console_frames_schema.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "server/http/input_message.hpp"
#include "server/http/replay_socket.hpp"
#include "server/session/session_provenance.hpp"

namespace leadtime::console_wire {
namespace {

using nlohmann::json;

json shared_frame_cases() {
  std::ifstream in(std::string(LEADTIME_TEST_SUPPORT_DIR) + "/console_frame_cases.json");
  std::stringstream text;
  text << in.rdbuf();
  return json::parse(text.str());
}

// A case's frame: its base changed as the case says (the node test applies the same).
json frame_of_case(const json& cases, const json& c) {
  json frame = cases["bases"][c["base"].get<std::string>()];
  for (const auto& change : c.value("set", json::array()))
    frame[json::json_pointer(change[0].get<std::string>())] = change[1];
  for (const auto& at : c.value("remove", json::array())) {
    const json::json_pointer p(at.get<std::string>());
    json& holder = frame.at(p.parent_pointer());
    if (holder.is_array()) {
      holder.erase(std::stoul(p.back()));
    } else {
      holder.erase(p.back());
    }
  }
  if (c.contains("fill")) {
    const json copy = frame.at(json::json_pointer(c["fill"][2].get<std::string>()));
    frame[json::json_pointer(c["fill"][0].get<std::string>())] = json(c["fill"][1].get<std::size_t>(), copy);
  }
  return frame;
}

std::string first_fault(const std::optional<SchemaViolation>& v) {
  return v ? v->path : "(valid)";
}

TEST(ConsoleFramesSchema, IsBuiltInWithADefinitionOfEveryFrame) {
  const JsonSchema& schema = console_frames_schema();
  for (const char* def : {"role_frame", "error_frame", "scene_frame", "state_frame", "input_frame", "arm_target_frame",
                          "client_info_frame", "replay_control_frame"}) {
    EXPECT_TRUE(schema.has_def(def)) << def;
  }
  EXPECT_EQ(&console_frames_schema(), &schema) << "compiled once";
}

// tests/browser/frame_schema_parts.test.mjs runs the same cases through ajv.
TEST(ConsoleFramesSchema, JudgesTheSharedCasesAsAjvDoes) {
  const json cases = shared_frame_cases();
  const JsonSchema& schema = console_frames_schema();
  int valid = 0;
  int refused = 0;
  for (const auto& c : cases["cases"]) {
    const std::string name = c["name"].get<std::string>();
    const json frame = frame_of_case(cases, c);
    const bool ok = c["valid"].get<bool>();
    const std::string fault = ok ? "(valid)" : c["path"].get<std::string>();
    const std::string def = c["def"].get<std::string>();
    if (!def.empty()) {
      EXPECT_EQ(first_fault(schema.validate(frame, def)), fault) << name << ", against $defs/" << def;
    }
    EXPECT_EQ(first_fault(schema.validate(frame)), ok ? fault : c.value("whole_path", fault))
        << name << ", against the whole schema";
    (ok ? valid : refused) += 1;
  }
  EXPECT_GE(valid, 15);
  EXPECT_GE(refused, 60);
}

// What the console sends, the server's own readers take exactly when the
// schema does (server/http/input_message.cpp, replay_socket.cpp).
TEST(ConsoleFramesSchema, TakesTheConsolesFramesExactlyWhenTheServerDoes) {
  const json cases = shared_frame_cases();
  const JsonSchema& schema = console_frames_schema();
  int compared = 0;
  for (const auto& c : cases["cases"]) {
    const std::string base = c["base"].get<std::string>();
    const json frame = frame_of_case(cases, c);
    const bool schema_takes = !schema.validate(frame);
    bool server_takes = false;
    if (base == "input" || base == "arm_target" || base == "client_info") {
      server_takes = !std::holds_alternative<std::string>(server::parse_input_message(frame.dump()));
    } else if (base == "replay_control") {
      server::ReplayClock clock;
      server_takes = server::apply_replay_control(frame.dump(), 1e6, clock).empty();
    } else {
      continue;
    }
    EXPECT_EQ(schema_takes, server_takes) << c["name"].get<std::string>();
    ++compared;
  }
  EXPECT_GE(compared, 20);
}

TEST(ConsoleFramesSchema, ItsStereoModesAndInputSourcesAreTheServersOwn) {
  const json cases = shared_frame_cases();
  const JsonSchema& schema = console_frames_schema();
  json info = cases["bases"]["client_info"];
  std::size_t modes = 0;
  for (const auto mode : server::stereo_modes) {
    info["stereo_mode"] = std::string(mode);
    EXPECT_FALSE(schema.validate(info, "client_info_frame")) << mode;
    EXPECT_TRUE(std::holds_alternative<server::ClientInfo>(server::parse_input_message(info.dump()))) << mode;
    ++modes;
  }
  EXPECT_EQ(modes, 6u);
  json input = cases["bases"]["input"];
  for (const char* source : {"keyboard", "pad", "gamepad", "xr", "haptic", "touch", "script", "synthetic", "mind"}) {
    input["source"] = source;
    const bool schema_takes = !schema.validate(input, "input_frame");
    const bool server_takes = std::holds_alternative<server::OperatorInput>(server::parse_input_message(input.dump()));
    EXPECT_EQ(schema_takes, server_takes) << source;
    EXPECT_EQ(server_takes, std::string(source) != "mind") << source;
  }
}

}  // namespace
}  // namespace leadtime::console_wire
