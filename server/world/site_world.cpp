#include "server/world/site_world.hpp"

#include "server/http/json_text.hpp"
#include "server/world/scene_json.hpp"

namespace leadtime::server {

haptics::ObstacleFieldParams obstacle_field_params(const ServerConfig& config) {
  auto p = haptics::ObstacleFieldParams::for_robot(config.robot, config.haptics.mapping);
  p.speed_samples = static_cast<std::size_t>(config.haptics.speed_samples);
  p.curvature_samples = static_cast<std::size_t>(config.haptics.curvature_samples);
  p.k_obstacle_n_m2 = config.haptics.obstacle_gain_n_m2;
  return p;
}

SiteWorld::SiteWorld(world::WorldMap map, const ServerConfig& config)
    : map_(std::move(map)),
      collision_(map_, config.robot.radius_m),
      obstacles_(collision_, obstacle_field_params(config)),
      scene_(scene_json(map_, config.robot.radius_m)),
      scene_frame_(std::make_shared<const std::string>(json_text(scene_))) {}

std::unique_ptr<SiteWorld> SiteWorld::load(const std::filesystem::path& file, const ServerConfig& config) {
  return std::make_unique<SiteWorld>(world::load_world_map(file), config);
}

}  // namespace leadtime::server
