#pragma once

// What the bridge needs from a haptic device, whatever its maker. A backend
// (the `sim` handle, an SDL game controller, a 3D mouse, a vendor SDK such as
// Force Dimension's DHD or 3D Systems' OpenHaptics) is one class implementing
// HapticDevice plus one line in device_factory.cpp.
//
// Device coordinates, as on the wire (shared/protocol/bridge_wire.hpp): x to
// the operator's right, y away from the operator, z up; metres, m/s, newtons.
//
// Threads: the device is constructed and destroyed on the main thread and
// then used only by the device loop, which calls read() once per cycle and
// then apply_force() once. read() and apply_force() run on that real-time
// thread: they must not lock for long, allocate or sleep beyond what the
// vendor's own driver call does, and must not throw.

#include <Eigen/Core>
#include <chrono>
#include <cstdint>
#include <string>

namespace leadtime::bridge {

// An axis-aligned box [m] in device coordinates.
struct Workspace {
  Eigen::Vector3d min_m{-0.08, -0.08, -0.06};
  Eigen::Vector3d max_m{0.08, 0.08, 0.06};

  [[nodiscard]] Eigen::Vector3d centre_m() const noexcept { return 0.5 * (min_m + max_m); }
  [[nodiscard]] Eigen::Vector3d half_size_m() const noexcept { return 0.5 * (max_m - min_m); }
};

struct DeviceInfo {
  std::string backend;        // the factory name: "sim", "joystick", "spacenav", ...
  std::string model;          // what the device says it is, for the hello and the logs
  double force_limit_n = 0;   // the largest force the bridge asks for [N]; forces are scaled down to it
  Workspace workspace;        // where the handle can go
  bool renders_force = false;  // false: apply_force() is ignored or only approximated (e.g. rumble)
  bool simulated = false;      // sets the device_simulated flag of every device frame
};

// One sample of the device.
struct DeviceState {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();
  std::uint32_t buttons = 0;  // bit i: button i held (each backend documents its numbering)
  // The operator holds the device and means it: the dead-man switch is held,
  // or the device has no such switch and is working. A device that has
  // failed or been unplugged reports false; the bridge then renders no force.
  bool engaged = false;
};

class HapticDevice {
 public:
  virtual ~HapticDevice() = default;

  [[nodiscard]] virtual const DeviceInfo& info() const noexcept = 0;

  // Samples the device at `now` (the device loop's clock, which may be a
  // virtual one: simulated devices integrate up to exactly this time). Called
  // once per cycle with non-decreasing times.
  [[nodiscard]] virtual DeviceState read(std::chrono::nanoseconds now) noexcept = 0;

  // Renders `force_n` [N] from the last read() until the next call. The
  // caller has already limited it to info().force_limit_n.
  virtual void apply_force(const Eigen::Vector3d& force_n) noexcept = 0;
};

}  // namespace leadtime::bridge
