#include "server/session/haptic_params.hpp"

namespace leadtime::server {

haptics::HapticLoopParams haptic_loop_params(const ServerConfig& config) {
  haptics::HapticLoopParams p;
  p.predictor.robot = config.robot;
  p.predictor.odometry_time_constant = config.odometry_filter;
  p.predictor.laser_time_constant = config.laser_filter;
  p.mapping = config.haptics.mapping;
  p.forces = config.haptics.forces;
  p.coupling = config.haptics.coupling;
  p.handle_mass_kg = config.haptics.handle_mass_kg;
  p.device_timeout = config.haptics.device_timeout;
  return p;
}

}  // namespace leadtime::server
