#pragma once

// Parts of the console's state frame (docs/console-frames.md) that more than
// one producer writes: the live session and the replay.

#include <nlohmann/json.hpp>
#include <span>

#include "shared/models/ball_funnel.hpp"

namespace leadtime::server {

// `state.catching.trajectory`: the funnel's samples, or null when there are none.
[[nodiscard]] nlohmann::json funnel_json(std::span<const models::FunnelSample> samples);

}  // namespace leadtime::server
