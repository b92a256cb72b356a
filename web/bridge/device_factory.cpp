#include "web/bridge/device_factory.hpp"

#include "web/bridge/sim_device.hpp"
#include "shared/core/error.hpp"
#if LEADTIME_BRIDGE_HAVE_SDL2
#include "web/bridge/joystick_device.hpp"
#endif
#if LEADTIME_BRIDGE_HAVE_SPNAV
#include "web/bridge/spacenav_device.hpp"
#endif

namespace leadtime::bridge {
namespace {

using Maker = std::unique_ptr<HapticDevice> (*)(const DeviceOptions&);

struct Backend {
  const char* name;
  const char* description;
  Maker make;  // nullptr: not built in
};

std::unique_ptr<HapticDevice> make_sim(const DeviceOptions& o) {
  return std::make_unique<SimDevice>(SimParams{}, HandScript::resolve(o.script, "--script"));
}

#if LEADTIME_BRIDGE_HAVE_SDL2
std::unique_ptr<HapticDevice> make_joystick(const DeviceOptions& o) {
  JoystickParams p;
  p.index = o.joystick_index;
  return std::make_unique<JoystickDevice>(p);
}
#else
constexpr Maker make_joystick = nullptr;
#endif

#if LEADTIME_BRIDGE_HAVE_SPNAV
std::unique_ptr<HapticDevice> make_spacenav(const DeviceOptions&) {
  return std::make_unique<SpacenavDevice>(SpacenavParams{});
}
#else
constexpr Maker make_spacenav = nullptr;
#endif

// One entry per backend.
const Backend backends[] = {
    {"sim", "simulated 0.15 kg handle held by a scripted hand (--script)", make_sim},
    {"joystick", "SDL2 game controller: left stick x/y, triggers z, A = dead-man, force as rumble", make_joystick},
    {"spacenav", "3D mouse through spacenavd (libspnav): translations move the handle, no force", make_spacenav},
};

}  // namespace

const std::vector<BackendInfo>& device_backends() {
  static const std::vector<BackendInfo> list = [] {
    std::vector<BackendInfo> out;
    for (const Backend& b : backends) out.push_back({b.name, b.description, b.make != nullptr});
    return out;
  }();
  return list;
}

std::unique_ptr<HapticDevice> make_device(std::string_view name, const DeviceOptions& options) {
  std::string available;
  for (const Backend& b : backends) {
    if (b.make != nullptr) available += (available.empty() ? "" : ", ") + std::string(b.name);
  }
  for (const Backend& b : backends) {
    if (name != b.name) continue;
    if (b.make == nullptr) {
      throw Error("--device " + std::string(name) + ": this leadtime-bridge was built without it (its library was "
                  "not found at build time); available: " + available);
    }
    return b.make(options);
  }
  throw Error("--device '" + std::string(name) + "': no such backend; available: " + available);
}

}  // namespace leadtime::bridge
