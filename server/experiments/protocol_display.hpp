#pragma once

// What a study's subject sees and is told (a protocol's `display` block,
// docs/protocols.md#display). The defaults are the thesis's subjects' view
// (§4.3, §4.6): the room, the ball τv ahead with its projected trajectory and
// uncertainty funnel, the can, the go and caught sounds, and a home position
// the can is brought to before each throw; plus the instructions shown before
// the first trial, in words that fit the task and what the subjects are told.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

namespace leadtime::server::experiments {

enum class Task : std::uint8_t;
enum class Instruction : std::uint8_t;

struct Display {
  bool scene = true;        // the room and its things
  bool ball = true;         // catching: the ball, τv ahead
  bool trajectory = true;   // catching: the ball's projected trajectory
  bool funnel = true;       // catching: the 2σ funnel about the trajectory
  bool home_marker = true;  // catching: where the can is brought before each throw
  bool cues = true;         // the "go" and "caught" sounds
  std::string instructions;  // shown before the first trial; never empty once parsed
};

// The block as the protocol file gives it (null: absent, every default);
// `where` prefixes a fault ("p.json: display: "). A catching field in a
// driving protocol, and an uninformed protocol's instructions that speak of
// automatic catching or assistance, are refused naming the field.
[[nodiscard]] Display read_display(const nlohmann::json* block, const std::string& where, Task task,
                                   Instruction instruction);
// The block as read_display reads it, the fields of the task only.
[[nodiscard]] nlohmann::json display_json(const Display& d, Task task);
// What the subject's console takes in state.trial (docs/console-frames.md):
// display_json without the instructions, which come in their own field.
[[nodiscard]] nlohmann::json display_view(const Display& d, Task task);

}  // namespace leadtime::server::experiments
