#pragma once

#include <string>
#include <string_view>
#include <variant>

#include "server/session/session_core.hpp"
#include "server/session/session_provenance.hpp"

namespace leadtime::server {

// Parses one operator-input frame from a console, a drive input
//   {"type":"input","seq":7,"client_time_ms":1234.5,"speed_mps":0.8,
//    "curvature_per_m":-0.5,"source":"keyboard"}
// or, in a catching room, a target for the can's base (room frame, metres)
//   {"type":"arm_target","seq":8,"client_time_ms":1240.0,"base_m":[0.5,0.1,1.3],
//    "source":"pad"}
// or what the console is, sent on connect and whenever its display changes
//   {"type":"client_info","stereo_mode":"anaglyph","client":"console","version":"0.1.0"}
// or the operator's "ready" for a study's trials to begin (docs/console-frames.md)
//   {"type":"ready"}
// Returns the message, or a message naming what is wrong.
struct ReadyMessage {};
using InputMessage = std::variant<OperatorInput, ArmTargetInput, ClientInfo, ReadyMessage, std::string>;
[[nodiscard]] InputMessage parse_input_message(std::string_view text);

}  // namespace leadtime::server
