#include "server/experiments/protocol.hpp"

#include <algorithm>
#include <array>
#include <nlohmann/json.hpp>
#include <utility>

#include "server/config/json_fields.hpp"
#include "shared/core/error.hpp"
#include "shared/link/link_profile.hpp"
#include "shared/core/text_lines.hpp"

namespace leadtime::server::experiments {
namespace {

using nlohmann::json;

constexpr std::string_view format_line = "leadtime-protocol 1";
constexpr int max_trials = 10000;

template <typename E, std::size_t N>
E choice(JsonFields& f, const char* key, const std::array<std::pair<std::string_view, E>, N>& values, E fallback) {
  const auto text = f.text(key, 64);
  if (!text) return fallback;
  for (const auto& [name, value] : values) {
    if (name == *text) return value;
  }
  std::string allowed;
  for (const auto& [name, value] : values) allowed += (allowed.empty() ? "\"" : ", \"") + std::string(name) + "\"";
  f.fail(key, "must be one of " + allowed + " (not \"" + *text + "\")");
}

bool is_short_name(const std::string& s) {
  return !s.empty() && s.size() <= 64 &&
         std::all_of(s.begin(), s.end(), [](char c) { return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '-'; });
}

BlockShape read_block(JsonFields& f, const BlockShape& defaults) {
  BlockShape b = defaults;
  b.practice_trials = static_cast<int>(f.integer("practice_trials", 0, max_trials).value_or(defaults.practice_trials));
  b.recorded_sets = static_cast<int>(f.integer("recorded_sets", 0, max_trials).value_or(defaults.recorded_sets));
  b.trials_per_set = static_cast<int>(f.integer("trials_per_set", 1, max_trials).value_or(defaults.trials_per_set));
  b.pause_s = f.number("pause_s", 0.0, 3600.0).value_or(defaults.pause_s);
  b.pause_message = f.text("pause_message", 500).value_or(defaults.pause_message);
  if (b.recorded_trials() > max_trials) f.fail("recorded_sets", "times trials_per_set must be at most 10000");
  return b;
}

BlockShape read_block_object(const json& j, const std::string& where, const BlockShape& defaults) {
  JsonFields f(j, where);
  const BlockShape b = read_block(f, defaults);
  f.finish();
  return b;
}

Condition read_condition(const json& j, const std::string& where, Task task, const BlockShape& defaults) {
  JsonFields f(j, where);
  Condition c;
  c.system = f.required_text("system", 32);
  const auto systems = known_systems(task);
  if (std::find(systems.begin(), systems.end(), c.system) == systems.end()) {
    std::string allowed;
    for (const auto s : systems) allowed += (allowed.empty() ? "" : ", ") + std::string(s);
    f.fail("system", "\"" + c.system + "\" is not a " + std::string(to_string(task)) + " system (" + allowed + ")");
  }
  c.interface = choice(f, "interface",
                       std::array{std::pair{std::string_view("display"), std::string_view("display")},
                                  std::pair{std::string_view("xr"), std::string_view("xr")}},
                       std::string_view("display"));
  c.block = read_block(f, defaults);
  f.finish();
  if (c.block.trials() == 0) f.fail("recorded_sets", "leaves the block without a single trial");
  return c;
}

void check_sources(JsonFields& f, const Protocol& p) {
  if (p.task == Task::catching) {
    if (!p.course_map.empty()) f.fail("course_map", "is for driving protocols");
    if (p.balls == BallSource::live && p.launcher_pattern.empty()) {
      f.fail("launcher_pattern", "is required for live balls (a throw pattern file)");
    }
    if (p.balls == BallSource::recorded && p.recorded_balls.empty()) {
      f.fail("recorded_balls", "is required for recorded balls (a recording, docs/catching.md)");
    }
    if (p.balls == BallSource::recorded && p.robot == RobotKind::real) {
      f.fail("balls", "recorded balls need the simulated robot (a real arm needs real throws)");
    }
  } else {
    if (p.course_map.empty()) f.fail("course_map", "is required for driving protocols (a world map)");
    if (!p.launcher_pattern.empty() || !p.recorded_balls.empty()) {
      f.fail(p.launcher_pattern.empty() ? "recorded_balls" : "launcher_pattern", "is for catching protocols");
    }
  }
}

}  // namespace

std::string Condition::label() const { return interface == "display" ? system : system + "/" + interface; }

int Protocol::trials_per_subject() const noexcept {
  int n = familiarisation ? familiarisation->trials() : 0;
  for (const auto& c : conditions) n += c.block.trials();
  return n;
}

int Protocol::recorded_trials_per_subject() const noexcept {
  int n = 0;
  for (const auto& c : conditions) n += c.block.recorded_trials();
  return n;
}

std::string_view to_string(Task t) noexcept { return t == Task::catching ? "catching" : "driving"; }
std::string_view to_string(Instruction i) noexcept { return i == Instruction::informed ? "informed" : "uninformed"; }
std::string_view to_string(RobotKind r) noexcept { return r == RobotKind::simulated ? "simulated" : "real"; }
std::string_view to_string(BallSource b) noexcept { return b == BallSource::live ? "live" : "recorded"; }
std::string_view to_string(ArmDynamics a) noexcept { return a == ArmDynamics::limited ? "limited" : "unlimited"; }

std::vector<std::string_view> known_systems(Task task) {
  if (task == Task::catching) return {"A", "B", "C", "D", "automatic"};
  return {"forces", "no_forces"};
}

Protocol parse_protocol(std::string_view json_text, std::string_view source) {
  const std::string where = std::string(source) + ": ";
  json j;
  try {
    j = json::parse(json_text);
  } catch (const json::exception& e) {
    throw Error(where + "not valid JSON: " + e.what());
  }
  JsonFields f(j, where);
  if (f.required_text("format", 64) != format_line) {
    f.fail("format", "must be \"" + std::string(format_line) + "\" (the protocol format this build reads)");
  }
  Protocol p;
  p.name = f.required_text("name", 64);
  if (!is_short_name(p.name)) f.fail("name", "must be 1–64 of a–z, 0–9 and '-'");
  p.title = f.text("title", 200).value_or(p.name);
  p.description = f.text("description", 4000).value_or("");
  p.task = choice(f, "task", std::array{std::pair{std::string_view("catching"), Task::catching},
                                        std::pair{std::string_view("driving"), Task::driving}},
                  Task::catching);
  if (j.find("task") == j.end()) f.fail("task", "is required (\"catching\" or \"driving\")");
  p.robot = choice(f, "robot", std::array{std::pair{std::string_view("simulated"), RobotKind::simulated},
                                          std::pair{std::string_view("real"), RobotKind::real}},
                   RobotKind::simulated);
  p.instruction = choice(f, "instruction",
                         std::array{std::pair{std::string_view("informed"), Instruction::informed},
                                    std::pair{std::string_view("uninformed"), Instruction::uninformed}},
                         Instruction::uninformed);
  p.balls = choice(f, "balls", std::array{std::pair{std::string_view("live"), BallSource::live},
                                          std::pair{std::string_view("recorded"), BallSource::recorded}},
                   BallSource::live);
  p.arm_dynamics = choice(f, "arm_dynamics",
                          std::array{std::pair{std::string_view("limited"), ArmDynamics::limited},
                                     std::pair{std::string_view("unlimited"), ArmDynamics::unlimited}},
                          ArmDynamics::limited);
  p.launcher_pattern = f.text("launcher_pattern", 1000).value_or("");
  p.recorded_balls = f.text("recorded_balls", 1000).value_or("");
  p.course_map = f.text("course_map", 1000).value_or("");
  const bool time_limit_given = f.any("course_time_limit_s") != nullptr;
  p.course_time_limit_s = f.number("course_time_limit_s", 5.0, 3600.0).value_or(p.course_time_limit_s);
  p.virtual_delay_ms = f.number("virtual_delay_ms", 0.0, 5000.0).value_or(p.virtual_delay_ms);
  p.link_emulation = f.text("link_emulation", 500).value_or("");
  if (!p.link_emulation.empty()) {
    try {
      (void)link::LinkProfile::parse(p.link_emulation);
    } catch (const Error& e) {
      f.fail("link_emulation", std::string("is not a link profile: ") + e.what());
    }
  }
  for (auto [name, flag] :
       {std::pair{"counterbalance", &p.counterbalance}, std::pair{"redo_missed", &p.redo_missed},
        std::pair{"redo_interrupted_trials", &p.redo_interrupted_trials}, std::pair{"anonymous", &p.anonymous}}) {
    if (const auto* r = f.any(name)) {
      if (!r->is_boolean()) f.fail(name, "must be true or false");
      *flag = r->get<bool>();
    }
  }
  BlockShape defaults;
  if (const auto* d = f.object("defaults")) defaults = read_block_object(*d, where + "defaults: ", BlockShape{});
  if (const auto* fam = f.object("familiarisation")) {
    p.familiarisation = read_block_object(*fam, where + "familiarisation: ", BlockShape{0, 0, 1, 0.0, ""});
  }
  const auto* conditions = f.any("conditions");
  if (conditions == nullptr || !conditions->is_array() || conditions->empty()) {
    f.fail("conditions", "is required: a non-empty list of {\"system\": …}");
  }
  if (conditions->size() > 26) f.fail("conditions", "may list at most 26 conditions");
  for (std::size_t i = 0; i < conditions->size(); ++i) {
    p.conditions.push_back(
        read_condition((*conditions)[i], where + "conditions[" + std::to_string(i) + "]: ", p.task, defaults));
    for (std::size_t k = 0; k + 1 < p.conditions.size(); ++k) {
      if (p.conditions[k].label() == p.conditions.back().label()) {
        f.fail("conditions", "lists " + p.conditions.back().label() + " twice");
      }
    }
  }
  p.display = read_display(f.object("display"), where + "display: ", p.task, p.instruction);
  check_sources(f, p);
  if (time_limit_given && p.task != Task::driving) f.fail("course_time_limit_s", "is for driving protocols");
  f.finish();
  return p;
}

json protocol_json(const Protocol& p) {
  const auto block_json = [](const BlockShape& b) {
    json j{{"practice_trials", b.practice_trials},
           {"recorded_sets", b.recorded_sets},
           {"trials_per_set", b.trials_per_set},
           {"pause_s", b.pause_s}};
    if (!b.pause_message.empty()) j["pause_message"] = b.pause_message;
    return j;
  };
  json j{{"format", format_line},
         {"name", p.name},
         {"title", p.title},
         {"description", p.description},
         {"task", to_string(p.task)},
         {"robot", to_string(p.robot)},
         {"instruction", to_string(p.instruction)},
         {"counterbalance", p.counterbalance},
         {"virtual_delay_ms", p.virtual_delay_ms},
         {"redo_missed", p.redo_missed},
         {"redo_interrupted_trials", p.redo_interrupted_trials},
         {"anonymous", p.anonymous}};
  if (!p.link_emulation.empty()) j["link_emulation"] = p.link_emulation;
  if (p.task == Task::catching) {
    j["balls"] = to_string(p.balls);
    j["arm_dynamics"] = to_string(p.arm_dynamics);
    if (!p.launcher_pattern.empty()) j["launcher_pattern"] = p.launcher_pattern;
    if (!p.recorded_balls.empty()) j["recorded_balls"] = p.recorded_balls;
  } else {
    j["course_map"] = p.course_map;
    j["course_time_limit_s"] = p.course_time_limit_s;
  }
  if (p.familiarisation) j["familiarisation"] = block_json(*p.familiarisation);
  json conditions = json::array();
  for (const auto& c : p.conditions) {
    json cj = block_json(c.block);
    cj["system"] = c.system;
    cj["interface"] = c.interface;
    conditions.push_back(cj);
  }
  j["conditions"] = conditions;
  j["display"] = display_json(p.display, p.task);
  return j;
}

Protocol load_protocol(const std::filesystem::path& file) {
  return parse_protocol(read_text_file(file, "protocol"), file.string());
}

std::vector<Protocol> load_protocol_directory(const std::filesystem::path& dir) {
  std::vector<std::filesystem::path> files;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    if (entry.is_regular_file() && entry.path().extension() == ".json") files.push_back(entry.path());
  }
  if (ec) throw Error(dir.string() + ": cannot list the protocols: " + ec.message());
  std::sort(files.begin(), files.end());
  std::vector<Protocol> out;
  for (const auto& file : files) {
    out.push_back(load_protocol(file));
    for (std::size_t k = 0; k + 1 < out.size(); ++k) {
      if (out[k].name == out.back().name) throw Error(file.string() + ": name '" + out.back().name + "' is taken by another protocol");
    }
  }
  return out;
}

}  // namespace leadtime::server::experiments
