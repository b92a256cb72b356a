#pragma once

// The console frames' schema (docs/console-frames.schema.json: what the
// session and replay WebSockets carry), built into the program.

#include "shared/core/json_schema.hpp"

namespace leadtime::console_wire {

// Compiled on first use; its $defs name each frame ("state_frame", "scene_frame", ...).
[[nodiscard]] const JsonSchema& console_frames_schema();

}  // namespace leadtime::console_wire
