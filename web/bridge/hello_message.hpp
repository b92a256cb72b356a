#pragma once

// The text half of the bridge's WebSocket (docs/haptic-bridge.md): the hello
// the bridge sends once after the upgrade, and the server's text answers.
//   → {"type":"hello","device":"sim","name":"…","force_limit_n":8,"rate_hz":1000,
//      "workspace_m":{"x":[-0.08,0.08],"y":[-0.08,0.08],"z":[-0.06,0.06]}}
//   ← {"type":"welcome","session_id":3,"mode":"driving"}   ("catching" in a room with an arm)
//   ← {"type":"error","error":"another bridge drives this session"}   (at any time)

#include <cstdint>
#include <string>
#include <string_view>
#include <variant>

#include "web/bridge/device.hpp"

namespace leadtime::bridge {

[[nodiscard]] std::string make_hello(const DeviceInfo& info, double force_limit_n, double rate_hz);

struct Welcome {
  std::uint64_t session_id = 0;
  std::string mode;
};

struct ServerError {
  std::string reason;
};

using ServerText = std::variant<Welcome, ServerError>;

// Throws leadtime::Error saying what is wrong with a text that is neither.
[[nodiscard]] ServerText parse_server_text(std::string_view text);

}  // namespace leadtime::bridge
