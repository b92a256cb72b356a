#include "server/experiments/protocol_display.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <string_view>

#include "server/config/json_fields.hpp"
#include "server/experiments/protocol.hpp"

namespace leadtime::server::experiments {
namespace {

using nlohmann::json;

constexpr std::size_t max_instructions = 4000;

// The thesis's subjects were told what they would see and what to do (§4.5,
// §4.6); an uninformed subject hears nothing of the assistance.
constexpr std::string_view catching_instructions =
    "Balls will be thrown towards you. Move the can with your controller so that the ball lands in it. "
    "Before each throw, bring the can to the marked home position and hold it there until the throw comes. "
    "You will see the ball, the path it is expected to take, and a shaded funnel showing how sure that path is. "
    "Press Ready when you are ready to begin.";
constexpr std::string_view driving_instructions =
    "Drive the robot through the course, from the start to the finish, as quickly as you can without touching "
    "anything. Before each run, drive to the start and stop there; go when you hear the signal. "
    "Press Ready when you are ready to begin.";

// Words that would tell an uninformed subject of automatic catching or assistance.
constexpr std::array<std::string_view, 5> telling_words{"automatic", "assist", "take over", "takes over", "autonom"};

std::string lower(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

}  // namespace

Display read_display(const json* block, const std::string& where, Task task, Instruction instruction) {
  Display d;
  d.instructions = task == Task::catching ? catching_instructions : driving_instructions;
  if (block == nullptr) return d;
  JsonFields f(*block, where);
  const auto flag = [&](const char* key, bool& value, bool catching_only) {
    const json* r = f.any(key);
    if (r == nullptr) return;
    if (!r->is_boolean()) f.fail(key, "must be true or false");
    if (catching_only && task != Task::catching) f.fail(key, "is for catching protocols");
    value = r->get<bool>();
  };
  flag("scene", d.scene, false);
  flag("ball", d.ball, true);
  flag("trajectory", d.trajectory, true);
  flag("funnel", d.funnel, true);
  flag("home_marker", d.home_marker, true);
  flag("cues", d.cues, false);
  if (const auto text = f.text("instructions", max_instructions)) {
    if (std::all_of(text->begin(), text->end(), [](unsigned char c) { return std::isspace(c) != 0; })) {
      f.fail("instructions", "must say something (leave the field out for the default)");
    }
    d.instructions = *text;
  }
  if (instruction == Instruction::uninformed) {
    const std::string said = lower(d.instructions);
    for (const auto word : telling_words) {
      if (said.find(word) != std::string::npos) {
        f.fail("instructions", "mention \"" + std::string(word) +
                                   "\": an uninformed protocol's subjects are not told of automatic catching or assistance");
      }
    }
  }
  f.finish();
  return d;
}

json display_json(const Display& d, Task task) {
  json j = display_view(d, task);
  j["instructions"] = d.instructions;
  return j;
}

json display_view(const Display& d, Task task) {
  json j{{"scene", d.scene}, {"cues", d.cues}};
  if (task == Task::catching) {
    j["ball"] = d.ball;
    j["trajectory"] = d.trajectory;
    j["funnel"] = d.funnel;
    j["home_marker"] = d.home_marker;
  }
  return j;
}

}  // namespace leadtime::server::experiments
