#include "server/haptics/haptic_loop.hpp"

#include <algorithm>
#include <cmath>

namespace leadtime::haptics {

using std::chrono::nanoseconds;

namespace {

constexpr nanoseconds integration_step = std::chrono::milliseconds(1);

Eigen::Vector3d to_eigen(const bridge_wire::Vec3& v) noexcept { return {v.x, v.y, v.z}; }
bridge_wire::Vec3 to_wire(const Eigen::Vector3d& v) noexcept { return {v.x(), v.y(), v.z()}; }

}  // namespace

HapticLoop::HapticLoop(const HapticLoopParams& params, HapticChannels& channels, const ObstacleField* obstacles,
                       nanoseconds start)
    : params_(params), channels_(channels), obstacles_(obstacles), last_step_(start) {
  if (params_.arm) walls_.emplace(params_.arm->walls);
  last_.time = start;
}

void HapticLoop::step(nanoseconds now) noexcept {
  const nanoseconds elapsed = std::clamp(now - last_step_, nanoseconds{0}, params_.max_step);
  last_step_ = std::max(last_step_, now);
  const double dt_s = std::chrono::duration<double>(elapsed).count();

  (void)channels_.prediction.take(prediction_);
  const predict::Prediction& p = prediction_;

  DeviceInput input;
  if (channels_.device.take(input)) device_ = input;
  const bool connected = device_.connected && now - device_.received_at <= params_.device_timeout;
  const bool engaged = connected && (device_.frame.flags & bridge_wire::device_engaged) != 0;

  // Rotate on the spot (§3.5): while its button is held, entered only once the robot is stopped.
  const bool rotate_asked =
      engaged && !walls_ && (device_.frame.buttons & (1U << params_.rotate_button)) != 0;
  if (!rotate_asked) {
    rotate_mode_ = false;
  } else if (!rotate_mode_ && std::abs(p.simulated.speed_mps) < params_.forces.rotate_entry_speed_mps) {
    rotate_mode_ = true;
  }

  const drive::Command previous = last_.command;
  curvature_.update(p.simulated.speed_mps, p.simulated.turn_rate_radps,
                    previous.mode == drive::Command::Mode::arc ? previous.curvature_per_m : curvature_.value(), dt_s);
  const FeltState felt{p.simulated.speed_mps, curvature_.value(), p.simulated.turn_rate_radps};

  // Obstacles are sampled once per cycle around the handle's command, from the robot as it will be.
  Eigen::Vector2d obstacle = Eigen::Vector2d::Zero();
  std::size_t collision_points = 0;
  const bool catching = walls_.has_value();
  if (obstacles_ != nullptr && !rotate_mode_ && !catching &&
      channels_.obstacle_forces.load(std::memory_order_relaxed)) {
    const drive::Command at_handle = handle_command(params_.forces, params_.mapping, params_.robot,
                                                    handle_position_m_.head<2>(), false);
    const ObstacleForce f =
        obstacles_->compute({p.corrected.x_m, p.corrected.y_m, p.corrected.heading_rad}, at_handle);
    obstacle = {f.fx_n, f.fy_n};
    collision_points = f.collision_points;
  }

  // The handle moves under the force laws and the coupling, in steps short
  // enough for the coupling's stiffness.
  const Eigen::Vector3d device_position = to_eigen(device_.frame.position_m);
  const Eigen::Vector3d device_velocity = to_eigen(device_.frame.velocity_mps);
  DrivingForces driving;
  Eigen::Vector3d environment = Eigen::Vector3d::Zero();
  Eigen::Vector3d coupling = Eigen::Vector3d::Zero();
  const auto substeps = std::max<nanoseconds::rep>(1, (elapsed + integration_step - nanoseconds{1}) / integration_step);
  const double h = dt_s / static_cast<double>(substeps);
  for (nanoseconds::rep i = 0; i < substeps && dt_s > 0.0; ++i) {
    if (catching) {
      // The handle moves freely in 3D; only the virtual walls push back.
      environment = wall_force_on_handle();
    } else {
      driving = driving_forces(params_.forces, params_.mapping, handle_position_m_.head<2>(),
                               handle_velocity_mps_.head<2>(), felt, rotate_mode_);
      const Eigen::Vector2d planar = driving.total() + obstacle;
      environment = {planar.x(), planar.y(),
                     -params_.z_lock_n_per_m * handle_position_m_.z() -
                         params_.z_lock_damping_n_s_per_m * handle_velocity_mps_.z()};
    }
    // The device pulls the handle as the handle pulls the device (the bridge renders the opposite).
    coupling = engaged ? Eigen::Vector3d(-coupling_force(params_.coupling, device_position, device_velocity,
                                                         handle_position_m_, handle_velocity_mps_))
                       : Eigen::Vector3d::Zero();
    integrate_handle(environment + coupling, h);
  }

  const drive::Command command = catching ? drive::Command{}
                                          : handle_command(params_.forces, params_.mapping, params_.robot,
                                                           handle_position_m_.head<2>(), rotate_mode_);
  const Eigen::Vector3d target =
      catching ? walls_->project_inside(arm_target(handle_position_m_)) : Eigen::Vector3d::Zero();
  channels_.command.publish(HandleCommand{command, now, engaged, rotate_mode_, catching, to_wire(target)});

  bridge_wire::HandleFrame frame;
  frame.device_sequence = device_.frame.sequence;
  frame.server_time = now;
  frame.position_m = to_wire(handle_position_m_);
  frame.velocity_mps = to_wire(handle_velocity_mps_);
  frame.stiffness_n_per_m = params_.coupling.stiffness_n_per_m;
  frame.damping_n_s_per_m = params_.coupling.damping_n_s_per_m;
  frame.environment_force_n = to_wire(environment);
  frame.flags = (connected ? bridge_wire::handle_active : 0U) | (rotate_mode_ ? bridge_wire::handle_rotate_mode : 0U);
  channels_.handle.publish(frame);

  if (connected) {
    HapticSample sample;
    sample.time = now;
    sample.device_sequence = device_.frame.sequence;
    sample.device_position_m = device_.frame.position_m;
    sample.device_velocity_mps = device_.frame.velocity_mps;
    sample.buttons = device_.frame.buttons;
    sample.engaged = engaged;
    sample.rotate_mode = rotate_mode_;
    sample.handle_position_m = frame.position_m;
    sample.environment_force_n = frame.environment_force_n;
    sample.coupling_force_n = to_wire(coupling);
    sample.obstacle_fx_n = obstacle.x();
    sample.obstacle_fy_n = obstacle.y();
    sample.collision_points = static_cast<std::uint32_t>(collision_points);
    sample.command = command;
    if (!channels_.samples.try_push(sample)) channels_.samples_dropped.fetch_add(1, std::memory_order_relaxed);
  }

  last_.time = now;
  last_.prediction = p;
  last_.handle_position_m = handle_position_m_;
  last_.handle_velocity_mps = handle_velocity_mps_;
  last_.driving = driving;
  last_.obstacle_n = obstacle;
  last_.collision_points = collision_points;
  last_.environment_n = environment;
  last_.coupling_on_handle_n = coupling;
  last_.device_connected = connected;
  last_.device_engaged = engaged;
  last_.rotate_mode = rotate_mode_;
  last_.command = command;
  last_.arm_target_m = target;
}

Eigen::Vector3d HapticLoop::arm_target(const Eigen::Vector3d& handle_m) const noexcept {
  return params_.arm->home_base_m + params_.arm->scale * (params_.arm->room_from_device * handle_m);
}

Eigen::Vector3d HapticLoop::wall_force_on_handle() const noexcept {
  const ArmHandleParams& a = *params_.arm;
  const Eigen::Vector3d target_velocity = a.scale * (a.room_from_device * handle_velocity_mps_);
  const Eigen::Vector3d on_target = walls_->force_n(arm_target(handle_position_m_), target_velocity);
  return a.room_from_device.transpose() * on_target / a.scale;
}

void HapticLoop::integrate_handle(const Eigen::Vector3d& force_n, double dt_s) noexcept {
  // Semi-implicit Euler: velocity first, then position with the new velocity.
  handle_velocity_mps_ += force_n * (dt_s / params_.handle_mass_kg);
  handle_position_m_ += handle_velocity_mps_ * dt_s;
  for (int axis = 0; axis < 3; ++axis) {
    const double limit = params_.handle_workspace_m;
    if (std::abs(handle_position_m_[axis]) > limit) {
      handle_position_m_[axis] = std::copysign(limit, handle_position_m_[axis]);
      handle_velocity_mps_[axis] = 0.0;
    }
  }
}

}  // namespace leadtime::haptics
