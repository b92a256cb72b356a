#pragma once

// The arm of shared/data/maps/catching.map, for tests: a puma-like arm on a 0.75 m
// table at the room's origin, facing +x (towards the launcher).

#include "shared/models/arm_controller.hpp"
#include "shared/world/world_map.hpp"

namespace leadtime::testing {

inline world::ArmMount catching_room_mount() {
  world::ArmMount m;
  m.name = "catcher";
  m.model = "puma-like";
  m.base_height_m = 0.75;
  return m;
}

inline models::ArmPlacement catching_room_placement() { return models::place_arm(catching_room_mount()); }

}  // namespace leadtime::testing
