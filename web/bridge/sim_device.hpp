#pragma once

// The `sim` backend: a simulated impedance-type haptic device, for tests and
// for running the whole loop without hardware. A handle of mass m with a
// little viscous friction moves in 3D inside the workspace box (soft end
// stops at its faces), held by the operator's hand: a passive spring-damper
// whose anchor follows a HandScript.
//
//   m·a = F_device + k_h·(anchor − x) + b_h·(anchor' − v) − c·v + F_stops
//
// read(now) integrates exactly up to `now` (symplectic Euler in sub-steps of
// at most max_substep), holding the force last given to apply_force(), so
// the device runs on whatever clock the loop runs on, virtual or real. The
// script's time starts at the first read(). Works are integrated with each
// sub-step's mean velocity, so they add up exactly to the kinetic energy.

#include <chrono>

#include "web/bridge/device.hpp"
#include "web/bridge/hand_script.hpp"

namespace leadtime::bridge {

struct SimParams {
  double mass_kg = 0.15;
  double friction_n_s_per_m = 0.5;  // viscous, to the ground
  double hand_stiffness_n_per_m = 300.0;
  double hand_damping_n_s_per_m = 5.0;
  double stop_stiffness_n_per_m = 3000.0;  // end stops beyond the workspace faces
  double stop_damping_n_s_per_m = 20.0;    // only while moving further out, so the stops do not stick
  double force_limit_n = 8.0;
  Workspace workspace;
  std::chrono::nanoseconds max_substep{100'000};
};

// Energy bookkeeping since the first read() [J].
struct SimEnergy {
  double device_work_j = 0.0;    // ∫ F_device·v: what the rendered force put into the handle
  double hand_work_j = 0.0;      // ∫ F_hand·v: what the hand put in
  double friction_work_j = 0.0;  // ∫ −c·v·v ≤ 0
  double stop_work_j = 0.0;      // ∫ F_stops·v
  double kinetic_j = 0.0;        // ½·m·|v|²
};

class SimDevice final : public HapticDevice {
 public:
  // Throws leadtime::Error for a non-positive mass, force limit or sub-step,
  // negative friction or gains, or an empty workspace.
  SimDevice(SimParams params, HandScript script);

  [[nodiscard]] const DeviceInfo& info() const noexcept override { return info_; }
  [[nodiscard]] DeviceState read(std::chrono::nanoseconds now) noexcept override;
  void apply_force(const Eigen::Vector3d& force_n) noexcept override;

  // The state at the last read(), for tests and energy accounting.
  [[nodiscard]] const Eigen::Vector3d& position_m() const noexcept { return position_m_; }
  [[nodiscard]] const Eigen::Vector3d& velocity_mps() const noexcept { return velocity_mps_; }
  [[nodiscard]] const Eigen::Vector3d& applied_force_n() const noexcept { return device_force_n_; }
  // The force the hand exerts on the handle [N] and the anchor it pulls toward.
  [[nodiscard]] Eigen::Vector3d hand_force_n() const noexcept;
  [[nodiscard]] const AnchorSample& anchor() const noexcept { return anchor_; }
  [[nodiscard]] const SimEnergy& energy() const noexcept { return energy_; }
  [[nodiscard]] const SimParams& params() const noexcept { return params_; }
  // Time of the last read(), on the caller's clock.
  [[nodiscard]] std::chrono::nanoseconds time() const noexcept { return time_; }

 private:
  void substep(double h_s, double t_end_s) noexcept;
  [[nodiscard]] Eigen::Vector3d stop_force_n(const Eigen::Vector3d& x, const Eigen::Vector3d& v) const noexcept;
  [[nodiscard]] Eigen::Vector3d hand_force_n(const AnchorSample& a, const Eigen::Vector3d& x,
                                             const Eigen::Vector3d& v) const noexcept;

  SimParams params_;
  HandScript script_;
  DeviceInfo info_;
  bool started_ = false;
  std::chrono::nanoseconds start_{0};
  std::chrono::nanoseconds time_{0};
  Eigen::Vector3d position_m_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_mps_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d device_force_n_ = Eigen::Vector3d::Zero();
  AnchorSample anchor_;
  SimEnergy energy_;
};

}  // namespace leadtime::bridge
