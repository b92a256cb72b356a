#pragma once

// The robot site's world as the server holds it, loaded once at start from
// the world map: the map, the map grown by the robot radius (collisions),
// the obstacle field the haptic loops sample, and the scene the consoles
// draw. Immutable once loaded, so every session's thread may read it.

#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "server/config/server_config.hpp"
#include "server/haptics/obstacle_field.hpp"
#include "shared/world/collision_world.hpp"
#include "shared/world/world_map.hpp"

namespace leadtime::server {

class SiteWorld {
 public:
  // Throws leadtime::Error naming the file, line and reason for a bad map.
  SiteWorld(world::WorldMap map, const ServerConfig& config);
  SiteWorld(const SiteWorld&) = delete;
  SiteWorld& operator=(const SiteWorld&) = delete;

  [[nodiscard]] static std::unique_ptr<SiteWorld> load(const std::filesystem::path& file, const ServerConfig& config);

  [[nodiscard]] const world::WorldMap& map() const noexcept { return map_; }
  [[nodiscard]] const world::CollisionWorld& collision() const noexcept { return collision_; }
  [[nodiscard]] const haptics::ObstacleField& obstacles() const noexcept { return obstacles_; }
  [[nodiscard]] const nlohmann::json& scene() const noexcept { return scene_; }
  // The scene serialized once, as the first frame of every console's stream.
  [[nodiscard]] const std::shared_ptr<const std::string>& scene_frame() const noexcept { return scene_frame_; }

 private:
  world::WorldMap map_;
  world::CollisionWorld collision_;
  haptics::ObstacleField obstacles_;
  nlohmann::json scene_;
  std::shared_ptr<const std::string> scene_frame_;
};

// The obstacle field's parameters as the config sets them.
[[nodiscard]] haptics::ObstacleFieldParams obstacle_field_params(const ServerConfig& config);

}  // namespace leadtime::server
