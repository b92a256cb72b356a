#pragma once

// The world map as the console's scene description (thesis §3.4.1,
// "Graphics": the same map that gives the obstacle forces builds the scene).
// The page draws what this says; nothing of the room is hard-coded there.

#include <nlohmann/json.hpp>

#include "shared/world/world_map.hpp"

namespace leadtime::server {

// {"type":"scene","source":…,"room":{…},"entities":[…]} with every length in
// metres and every angle in radians; `robot_radius_m` says how far the
// collision test grows each thing.
[[nodiscard]] nlohmann::json scene_json(const world::WorldMap& map, double robot_radius_m);

}  // namespace leadtime::server
