#include "web/bridge/spacenav_device.hpp"

// The AF_UNIX protocol only: keeps Xlib (and its macros, which clash with
// Eigen's names) out of this file.
#include <spnav_config.h>
#undef SPNAV_USE_X11
#include <spnav.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "shared/core/error.hpp"

namespace leadtime::bridge {

SpacenavDevice::SpacenavDevice(SpacenavParams params) : params_(std::move(params)) {
  if (!(params_.full_scale > 0.0) || !(params_.return_time_s > 0.0) || !(params_.force_limit_n > 0.0)) {
    throw Error("spacenav: full scale, return time and force limit must be positive");
  }
  if (spnav_open() == -1) {
    throw Error("--device spacenav: cannot connect to spacenavd (is the daemon running? start it with "
                "'systemctl start spacenavd' or 'spacenavd'; it listens on /var/run/spnav.sock)");
  }
  spnav_client_name("leadtime-bridge");
  char name[128] = {};
  if (spnav_dev_name(name, sizeof name) <= 0) name[0] = '\0';
  info_.backend = "spacenav";
  info_.model = name[0] != '\0' ? std::string(name) : std::string("spacenavd 3D mouse");
  info_.force_limit_n = params_.force_limit_n;
  info_.workspace = params_.workspace;
  info_.renders_force = false;
  info_.simulated = false;
}

SpacenavDevice::~SpacenavDevice() { spnav_close(); }

DeviceState SpacenavDevice::read(std::chrono::nanoseconds now) noexcept {
  spnav_event e;
  while (spnav_poll_event(&e) != 0) {
    if (e.type == SPNAV_EVENT_MOTION) {
      // spacenavd's frame is left-handed: x right, y up, z away from the user.
      const Eigen::Vector3d raw(e.motion.x, e.motion.z, e.motion.y);
      deflection_ = (raw / params_.full_scale).cwiseMax(-1.0).cwiseMin(1.0);
    } else if (e.type == SPNAV_EVENT_BUTTON && e.button.bnum >= 0 && e.button.bnum < 32) {
      const std::uint32_t bit = 1U << e.button.bnum;
      buttons_ = e.button.press != 0 ? (buttons_ | bit) : (buttons_ & ~bit);
    }
  }
  const Eigen::Vector3d target_m = deflection_.cwiseProduct(params_.workspace.half_size_m());
  if (started_ && now > last_read_) {
    const double dt_s = std::chrono::duration<double>(now - last_read_).count();
    // The exact solution of the first-order lag over dt.
    offset_m_ = target_m + (offset_m_ - target_m) * std::exp(-dt_s / params_.return_time_s);
  }
  started_ = true;
  last_read_ = now;
  DeviceState s;
  s.position_m = params_.workspace.centre_m() + offset_m_;
  s.velocity_mps = (target_m - offset_m_) / params_.return_time_s;
  s.buttons = buttons_;
  s.engaged = spnav_fd() >= 0;
  return s;
}

}  // namespace leadtime::bridge
