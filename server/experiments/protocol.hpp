#pragma once

// A study protocol as data (docs/protocols.md; thesis §3.6, §4.4–4.7):
// which task, which conditions (the assistance system, the operator's
// interface) each subject goes through in a counterbalanced order, how many
// practice and recorded trials each condition's block has and in how many
// sets with pauses between them, whether the operators are told about the
// assistance, a simulated or real robot, live throws from a launcher pattern
// or recorded balls, or a driving course map.
//
// The file is JSON (docs/protocols.md describes every field):
//
//   {"format": "leadtime-protocol 1", "name": "experiment-3", "task": "catching",
//    "robot": "real", "instruction": "uninformed",
//    "balls": "live", "launcher_pattern": "shared/data/throw-patterns/catching-window.throws",
//    "defaults": {"practice_trials": 12, "recorded_sets": 3, "trials_per_set": 12},
//    "conditions": [{"system": "A"}, {"system": "B"}, {"system": "C"}]}
//
// Read once and checked whole: a fault is leadtime::Error as
// "source: field: reason". Templates for the thesis's experiments ship in
// shared/data/protocols/.

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "server/experiments/protocol_display.hpp"

namespace leadtime::server::experiments {

enum class Task : std::uint8_t { catching, driving };
enum class Instruction : std::uint8_t { informed, uninformed };
enum class RobotKind : std::uint8_t { simulated, real };
enum class BallSource : std::uint8_t { live, recorded };
// The simulated arm's dynamics: its joint limits, or none (Experiment 1:
// the arm shown where it is commanded, never lagging).
enum class ArmDynamics : std::uint8_t { limited, unlimited };

// One block's shape: unrecorded practice trials, then recorded ones in sets.
struct BlockShape {
  int practice_trials = 0;
  int recorded_sets = 1;
  int trials_per_set = 1;
  double pause_s = 0.0;      // between sets (the practice set counts as one)
  std::string pause_message;  // shown to the operator during a pause
  [[nodiscard]] int recorded_trials() const noexcept { return recorded_sets * trials_per_set; }
  [[nodiscard]] int trials() const noexcept { return practice_trials + recorded_trials(); }
};

// One condition a subject goes through: a block.
struct Condition {
  std::string system;     // catching: A, B, C, D, automatic; driving: forces, no_forces
  std::string interface;  // display (stereo screen and a hand device) or xr (head-mounted)
  BlockShape block;
  [[nodiscard]] std::string label() const;  // "A", or "A/xr" where the interface matters
};

struct Protocol {
  std::string name;   // a short name, [a-z0-9-]
  std::string title;  // for people
  std::string description;
  Task task = Task::catching;
  RobotKind robot = RobotKind::simulated;
  Instruction instruction = Instruction::uninformed;
  bool counterbalance = true;  // the conditions' order by a balanced Latin square across subjects
  // Before the first condition, unrecorded (thesis Experiments 3–4: 20 throws
  // with the simulated arm and recorded balls to get acquainted).
  std::optional<BlockShape> familiarisation;
  std::vector<Condition> conditions;
  // Catching.
  BallSource balls = BallSource::live;
  std::string launcher_pattern;  // live balls: a throw pattern file
  std::string recorded_balls;    // recorded balls: a recording (docs/catching.md)
  ArmDynamics arm_dynamics = ArmDynamics::limited;
  // Driving.
  std::string course_map;  // a world map with the course (its `course` line, docs/world-maps.md)
  double course_time_limit_s = 180.0;  // a run not over by then ends incomplete
  // Both.
  double virtual_delay_ms = 100.0;
  std::string link_emulation;  // e.g. "delay=100ms" both ways; empty: the link as it is
  bool redo_missed = false;    // a missed throw is redone (Experiment 1: a miss shows no aim)
  // A trial the server stopped under (a crash, a kill) is run again when its session resumes.
  bool redo_interrupted_trials = true;
  // No identity or consent date asked of its subjects, and no name or contact kept (server/experiments/consent.hpp).
  bool anonymous = false;
  Display display;  // what the subject sees and is told (protocol_display.hpp)

  [[nodiscard]] int trials_per_subject() const noexcept;
  [[nodiscard]] int recorded_trials_per_subject() const noexcept;
};

[[nodiscard]] std::string_view to_string(Task t) noexcept;
[[nodiscard]] std::string_view to_string(Instruction i) noexcept;
[[nodiscard]] std::string_view to_string(RobotKind r) noexcept;
[[nodiscard]] std::string_view to_string(BallSource b) noexcept;
[[nodiscard]] std::string_view to_string(ArmDynamics a) noexcept;

// The systems a task knows (issue 8 builds them): the values "system" may take.
[[nodiscard]] std::vector<std::string_view> known_systems(Task task);

[[nodiscard]] Protocol parse_protocol(std::string_view json_text, std::string_view source);
// The protocol in the format parse_protocol reads, every field spelled out:
// as a study stores it and the API shows it.
[[nodiscard]] nlohmann::json protocol_json(const Protocol& p);
[[nodiscard]] Protocol load_protocol(const std::filesystem::path& file);
// Every *.json in `dir`, in name order; throws naming the first bad file.
[[nodiscard]] std::vector<Protocol> load_protocol_directory(const std::filesystem::path& dir);

}  // namespace leadtime::server::experiments
