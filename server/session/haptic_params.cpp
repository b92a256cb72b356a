#include "server/session/haptic_params.hpp"

#include "server/session/catching_room.hpp"

namespace leadtime::server {

haptics::HapticLoopParams haptic_loop_params(const ServerConfig& config, const std::optional<models::ArmPlacement>& arm) {
  haptics::HapticLoopParams p;
  p.robot = config.robot;
  p.mapping = config.haptics.mapping;
  p.forces = config.haptics.forces;
  p.coupling = config.haptics.coupling;
  p.handle_mass_kg = config.haptics.handle_mass_kg;
  p.device_timeout = config.haptics.device_timeout;
  if (arm) {
    haptics::ArmHandleParams a;
    a.walls = place_walls(*arm, CatchingParams{}.walls);
    a.home_base_m = arm->room_T_base * models::forward_kinematics(*arm->arm, arm->arm->home_rad)[models::arm_joints].translation();
    // Seen from behind the arm: away from the operator is where the arm
    // faces, right is the arm's −y, up is up.
    const Eigen::Matrix3d r = arm->room_T_base.linear();
    a.room_from_device.col(0) = -r.col(1);
    a.room_from_device.col(1) = r.col(0);
    a.room_from_device.col(2) = Eigen::Vector3d::UnitZ();
    p.arm = a;
  }
  return p;
}

}  // namespace leadtime::server
