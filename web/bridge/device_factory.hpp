#pragma once

// Picks a HapticDevice backend by name. To add one (a vendor SDK, say):
// write <vendor>_device.{hpp,cpp} implementing HapticDevice, add its entry to
// the table in device_factory.cpp, and, if it needs a library, find it in
// web/bridge/CMakeLists.txt the way libspnav is found.

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "web/bridge/device.hpp"

namespace leadtime::bridge {

// Everything a backend may be configured with from the command line.
struct DeviceOptions {
  std::string script = "drive-square";  // sim: a built-in script name or a waypoint file (--script)
  int joystick_index = 0;               // joystick: which SDL game controller (--joystick-index)
};

struct BackendInfo {
  std::string name;
  std::string description;
  bool built_in = false;  // false: known, but this build lacks its library
};

[[nodiscard]] const std::vector<BackendInfo>& device_backends();

// Throws leadtime::Error for an unknown backend or one not built in (listing
// the available ones), and for a device that cannot be opened (saying why).
[[nodiscard]] std::unique_ptr<HapticDevice> make_device(std::string_view name, const DeviceOptions& options);

}  // namespace leadtime::bridge
