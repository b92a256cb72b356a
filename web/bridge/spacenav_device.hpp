#pragma once

// The `spacenav` backend: a 3Dconnexion-style 3D mouse through the spacenavd
// daemon (libspnav, AF_UNIX protocol). Pushing the cap moves the handle; the
// handle glides back to the centre when it is let go:
//   p' = (u·half_size − p) / return_time,   u = deflection / full_scale ∈ [−1, 1]³
// so a held deflection u settles at p = u·half_size (a first-order lag,
// integrated exactly for each read's time step). Axes (spacenavd's defaults):
// cap right → x+, cap pushed away from you → y+, cap lifted → z+; rotations
// are ignored. Buttons: bit i = spacenavd button i. The device has no motors
// and no dead-man switch: engaged while spacenavd is connected; force is not
// rendered. If your axes differ, fix them in spnavcfg, not here.

#include <chrono>

#include "web/bridge/device.hpp"

namespace leadtime::bridge {

struct SpacenavParams {
  Workspace workspace;
  double full_scale = 350.0;     // spacenavd units of a full deflection
  double return_time_s = 0.3;    // of the glide back to the centre
  double force_limit_n = 1.0;    // nominal (no force is rendered)
};

class SpacenavDevice final : public HapticDevice {
 public:
  // Connects to spacenavd; throws leadtime::Error when it is not running.
  explicit SpacenavDevice(SpacenavParams params);
  ~SpacenavDevice() override;
  SpacenavDevice(const SpacenavDevice&) = delete;
  SpacenavDevice& operator=(const SpacenavDevice&) = delete;

  [[nodiscard]] const DeviceInfo& info() const noexcept override { return info_; }
  [[nodiscard]] DeviceState read(std::chrono::nanoseconds now) noexcept override;
  void apply_force(const Eigen::Vector3d&) noexcept override {}

 private:
  SpacenavParams params_;
  DeviceInfo info_;
  bool started_ = false;
  std::chrono::nanoseconds last_read_{0};
  Eigen::Vector3d deflection_ = Eigen::Vector3d::Zero();  // u, device axes
  Eigen::Vector3d offset_m_ = Eigen::Vector3d::Zero();    // p, from the centre
  std::uint32_t buttons_ = 0;
};

}  // namespace leadtime::bridge
