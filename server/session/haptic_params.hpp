#pragma once

// The haptic loop's parameters as the server's config sets them.

#include "server/config/server_config.hpp"
#include "server/haptics/haptic_loop.hpp"

namespace leadtime::server {

[[nodiscard]] haptics::HapticLoopParams haptic_loop_params(const ServerConfig& config);

}  // namespace leadtime::server
