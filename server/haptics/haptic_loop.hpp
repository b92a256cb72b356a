#pragma once

// One cycle of a session's haptics thread (docs/architecture.md, "Threads";
// thesis §3.4.1, "Haptic control"), without the thread: take the newest
// prediction (the driving room's predictor publishes it on the link's
// thread); take the newest device sample; move the virtual handle under the
// force laws (eq. 3.9) and the virtual coupling to the device (§2.3.1);
// publish the handle for the bridge and the handle's command for the link.
// Runs on an injected time, so tests step it on a virtual clock. Never locks,
// allocates or waits.

#include <Eigen/Core>
#include <chrono>
#include <cstdint>
#include <optional>

#include "server/haptics/force_laws.hpp"
#include "server/haptics/haptic_channels.hpp"
#include "server/haptics/handle_mapping.hpp"
#include "server/haptics/obstacle_field.hpp"
#include "server/haptics/virtual_walls.hpp"
#include "server/predict/smith_predictor.hpp"
#include "shared/haptics/virtual_coupling.hpp"

namespace leadtime::haptics {

// A catching room's handle (thesis §4.2.2, Fig. 4.9): the handle commands
// the can's base — home plus `scale` times the handle's offset, turned from
// the device's axes (x right, y away from the operator, z up) into the room
// — and the virtual walls push back on it where that target leaves the safe
// workspace. The walls' force on the target divided by the scale is the
// force on the handle, so their stiffness and damping are felt as given.
struct ArmHandleParams {
  VirtualWallsParams walls;  // placed in the room
  Eigen::Vector3d home_base_m = Eigen::Vector3d::Zero();  // where the centred handle puts the can's base
  Eigen::Matrix3d room_from_device = Eigen::Matrix3d::Identity();
  double scale = 2.5;  // room metres per handle metre: ±0.12 m of handle is ±0.30 m, the catching window
};

struct HapticLoopParams {
  drive::Params robot;  // the handle's command stays within its limits
  HandleMapping mapping;
  DrivingForceParams forces;
  CouplingParams coupling;
  double handle_mass_kg = 0.1;               // the virtual handle the force laws act on
  double z_lock_n_per_m = 400.0;             // driving uses the plane z = 0 only
  double z_lock_damping_n_s_per_m = 4.0;
  double handle_workspace_m = 0.12;          // the virtual handle stays within ±this on each axis
  std::chrono::nanoseconds device_timeout{std::chrono::milliseconds(20)};  // older sample: no device
  std::chrono::nanoseconds max_step{std::chrono::milliseconds(5)};         // longer gaps are not integrated whole
  unsigned rotate_button = 1;                // bit of DeviceFrame::buttons that asks for rotate mode
  std::optional<ArmHandleParams> arm;        // a catching room: the handle commands the can instead of driving
};

// What one cycle computed, for tests, benchmarks and the session's view.
struct CycleResult {
  std::chrono::nanoseconds time{0};
  predict::Prediction prediction;  // the one the forces were computed from
  Eigen::Vector3d handle_position_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d handle_velocity_mps = Eigen::Vector3d::Zero();
  DrivingForces driving;
  Eigen::Vector2d obstacle_n = Eigen::Vector2d::Zero();
  std::size_t collision_points = 0;
  Eigen::Vector3d environment_n = Eigen::Vector3d::Zero();  // all force laws on the handle
  Eigen::Vector3d coupling_on_handle_n = Eigen::Vector3d::Zero();
  bool device_connected = false;
  bool device_engaged = false;
  bool rotate_mode = false;
  drive::Command command;
  Eigen::Vector3d arm_target_m = Eigen::Vector3d::Zero();  // catching: the can base commanded, inside the walls
};

class HapticLoop {
 public:
  // `obstacles` may be null (no map): no obstacle force. It must outlive the loop.
  // Throws leadtime::Error for unusable virtual walls (params.arm).
  HapticLoop(const HapticLoopParams& params, HapticChannels& channels, const ObstacleField* obstacles,
             std::chrono::nanoseconds start);

  void step(std::chrono::nanoseconds now) noexcept;

  [[nodiscard]] const CycleResult& last() const noexcept { return last_; }
  [[nodiscard]] const HapticLoopParams& params() const noexcept { return params_; }

 private:
  void integrate_handle(const Eigen::Vector3d& force_n, double dt_s) noexcept;
  // Catching: the can base the handle commands (before the walls bound it).
  [[nodiscard]] Eigen::Vector3d arm_target(const Eigen::Vector3d& handle_m) const noexcept;
  [[nodiscard]] Eigen::Vector3d wall_force_on_handle() const noexcept;

  HapticLoopParams params_;
  HapticChannels& channels_;
  const ObstacleField* obstacles_;
  std::optional<VirtualWalls> walls_;
  CurvatureFilter curvature_;
  std::chrono::nanoseconds last_step_;
  Eigen::Vector3d handle_position_m_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d handle_velocity_mps_ = Eigen::Vector3d::Zero();
  DeviceInput device_;
  bool rotate_mode_ = false;
  predict::Prediction prediction_;  // the newest taken
  CycleResult last_;
};

}  // namespace leadtime::haptics
