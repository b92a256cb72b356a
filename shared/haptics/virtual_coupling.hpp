#pragma once

// The spring-damper virtual coupling of thesis §2.3.1 (Fig. 2.15) between the
// operator's device and the server's virtual handle, and a passivity observer
// (§2.3.2, eq. 2.1) for it. Both ends evaluate the same law: the bridge with
// its fresh device state and the newest handle state it has, the server with
// its own handle and the newest device sample. Between two ideal ends the
// coupling is a passive spring and damper; the observer shows how far the
// sampled, delayed one strays from that.

#include <Eigen/Core>
#include <algorithm>

namespace leadtime::haptics {

struct CouplingParams {
  double stiffness_n_per_m = 400.0;
  double damping_n_s_per_m = 4.0;
};

// The force the coupling exerts on the device [N]: toward the handle, and
// against their relative velocity. The handle feels the opposite.
[[nodiscard]] inline Eigen::Vector3d coupling_force(const CouplingParams& p, const Eigen::Vector3d& device_position_m,
                                                    const Eigen::Vector3d& device_velocity_mps,
                                                    const Eigen::Vector3d& handle_position_m,
                                                    const Eigen::Vector3d& handle_velocity_mps) noexcept {
  return p.stiffness_n_per_m * (handle_position_m - device_position_m) +
         p.damping_n_s_per_m * (handle_velocity_mps - device_velocity_mps);
}

// Scales `force` down to at most `limit_n` in magnitude, keeping its direction.
[[nodiscard]] inline Eigen::Vector3d limit_force(const Eigen::Vector3d& force_n, double limit_n) noexcept {
  const double magnitude = force_n.norm();
  if (!(limit_n > 0.0)) return Eigen::Vector3d::Zero();
  return magnitude > limit_n ? Eigen::Vector3d(force_n * (limit_n / magnitude)) : force_n;
}

// Energy bookkeeping of a two-port, eq. 2.1: with forces and velocities at
// each port positive in the same direction (the force the port's neighbour
// applies to the two-port), the energy the two-port has put out by time t is
//   E_out(t) = −∫ (f1·v1 + f2·v2) dτ,
// and a passive two-port keeps E_out(t) ≤ E(0) for every t.
class PassivityObserver {
 public:
  explicit PassivityObserver(double initial_energy_j = 0.0) noexcept : initial_energy_j_(initial_energy_j) {}

  // One sample of both ports, held for `dt_s`.
  void add(const Eigen::Vector3d& force1_n, const Eigen::Vector3d& velocity1_mps, const Eigen::Vector3d& force2_n,
           const Eigen::Vector3d& velocity2_mps, double dt_s) noexcept {
    const double power_in_w = force1_n.dot(velocity1_mps) + force2_n.dot(velocity2_mps);
    energy_out_j_ -= power_in_w * dt_s;
    if (power_in_w > 0.0) absorbed_j_ += power_in_w * dt_s;
    peak_energy_out_j_ = std::max(peak_energy_out_j_, energy_out_j_);
  }

  // −∫(f1·v1 + f2·v2): positive means net energy delivered by the two-port.
  [[nodiscard]] double energy_out_j() const noexcept { return energy_out_j_; }
  // The largest E_out seen so far; passivity holds while it stays ≤ E(0).
  [[nodiscard]] double peak_energy_out_j() const noexcept { return peak_energy_out_j_; }
  // All the energy that flowed in, counting only the inflowing samples.
  [[nodiscard]] double energy_absorbed_j() const noexcept { return absorbed_j_; }
  [[nodiscard]] bool passive() const noexcept { return peak_energy_out_j_ <= initial_energy_j_; }
  [[nodiscard]] double initial_energy_j() const noexcept { return initial_energy_j_; }

 private:
  double initial_energy_j_;
  double energy_out_j_ = 0.0;
  double peak_energy_out_j_ = 0.0;
  double absorbed_j_ = 0.0;
};

}  // namespace leadtime::haptics
