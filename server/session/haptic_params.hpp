#pragma once

// The haptic loop's parameters as the server's config sets them.

#include <optional>

#include "server/config/server_config.hpp"
#include "shared/models/arm_controller.hpp"
#include "server/haptics/haptic_loop.hpp"

namespace leadtime::server {

// In a catching room (`arm`), the handle commands the arm's can within its
// virtual walls (placed as the catching link places them).
[[nodiscard]] haptics::HapticLoopParams haptic_loop_params(const ServerConfig& config,
                                                           const std::optional<models::ArmPlacement>& arm = std::nullopt);

}  // namespace leadtime::server
