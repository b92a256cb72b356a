#include "web/bridge/bridge_core.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "shared/core/error.hpp"
#include "shared/haptics/virtual_coupling.hpp"

namespace leadtime::bridge {
namespace {

using std::chrono::nanoseconds;

Eigen::Vector3d vec(const bridge_wire::Vec3& v) noexcept { return {v.x, v.y, v.z}; }
bridge_wire::Vec3 wire_vec(const Eigen::Vector3d& v) noexcept { return {v.x(), v.y(), v.z()}; }

std::string number(double v) {
  std::string s = std::to_string(v);
  while (s.size() > 1 && s.back() == '0') s.pop_back();
  if (!s.empty() && s.back() == '.') s.pop_back();
  return s;
}

}  // namespace

std::string_view to_string(ForceState s) noexcept {
  switch (s) {
    case ForceState::rendering: return "rendering";
    case ForceState::disengaged: return "disengaged";
    case ForceState::disconnected: return "disconnected";
    case ForceState::no_handle: return "no_handle";
    case ForceState::stale: return "stale";
    case ForceState::inactive: return "inactive";
  }
  return "unknown";
}

ForceDecision force_to_render(const DeviceState& device, const ReceivedHandle& handle, bool connected, nanoseconds now,
                              nanoseconds stale_timeout, double force_limit_n) noexcept {
  ForceDecision d;
  if (!device.engaged) {
    d.state = ForceState::disengaged;
    return d;
  }
  if (!connected) {
    d.state = ForceState::disconnected;
    return d;
  }
  if (handle.count == 0) {
    d.state = ForceState::no_handle;
    return d;
  }
  // The network thread may stamp a frame a hair after this cycle took `now`.
  d.handle_age = std::max(nanoseconds{0}, now - handle.received_at);
  if (d.handle_age > stale_timeout) {
    d.state = ForceState::stale;
    return d;
  }
  const bridge_wire::HandleFrame& h = handle.frame;
  if ((h.flags & bridge_wire::handle_active) == 0) {
    d.state = ForceState::inactive;
    return d;
  }
  const double age_s = std::chrono::duration<double>(d.handle_age).count();
  const Eigen::Vector3d handle_velocity_mps = vec(h.velocity_mps);
  const Eigen::Vector3d handle_position_m = vec(h.position_m) + age_s * handle_velocity_mps;
  const haptics::CouplingParams coupling{h.stiffness_n_per_m, h.damping_n_s_per_m};
  d.force_n = haptics::limit_force(
      haptics::coupling_force(coupling, device.position_m, device.velocity_mps, handle_position_m, handle_velocity_mps),
      force_limit_n);
  if (!d.force_n.allFinite()) d.force_n.setZero();
  d.state = ForceState::rendering;
  return d;
}

BridgeCore::BridgeCore(HapticDevice& device, CoreConfig config)
    : device_(device), stale_timeout_(config.stale_timeout), force_limit_n_(config.force_limit_n) {
  const DeviceInfo& info = device_.info();
  if (stale_timeout_ <= nanoseconds{0} || stale_timeout_ >= max_stale_timeout) {
    throw Error("stale timeout " + number(std::chrono::duration<double, std::milli>(stale_timeout_).count()) +
                " ms: must be more than 0 and less than 10 ms (force must stop within 10 ms of losing the server)");
  }
  if (!std::isfinite(force_limit_n_) || force_limit_n_ < 0.0) {
    throw Error("force limit " + number(force_limit_n_) + " N: must be a positive number");
  }
  if (force_limit_n_ == 0.0) force_limit_n_ = info.force_limit_n;
  if (info.renders_force && force_limit_n_ > info.force_limit_n) {
    throw Error("force limit " + number(force_limit_n_) + " N: more than the " + info.backend + " device's own " +
                number(info.force_limit_n) + " N");
  }
  if (!(force_limit_n_ > 0.0)) throw Error("the " + info.backend + " device reports no force limit");
  frame_flags_ = info.simulated ? bridge_wire::device_simulated : 0U;
}

Cycle BridgeCore::step(nanoseconds now, const ReceivedHandle& newest, bool connected) noexcept {
  Cycle c;
  c.device = device_.read(now);

  bridge_wire::DeviceFrame& f = c.device_frame;
  f.sequence = next_sequence_++;
  f.device_time = now;
  f.position_m = wire_vec(c.device.position_m);
  f.velocity_mps = wire_vec(c.device.velocity_mps);
  f.buttons = c.device.buttons;
  f.flags = frame_flags_ | (c.device.engaged ? bridge_wire::device_engaged : 0U);
  sent_[f.sequence % send_log_size] = Sent{f.sequence, now};

  if (newest.count != last_handle_count_) {
    last_handle_count_ = newest.count;
    ++counters_.handles_seen;
    const Sent& s = sent_[newest.frame.device_sequence % send_log_size];
    if (newest.frame.device_sequence != 0 && s.sequence == newest.frame.device_sequence) {
      c.round_trip = newest.received_at - s.time;
    } else {
      ++counters_.unmatched_handles;
    }
  }

  c.force = force_to_render(c.device, newest, connected, now, stale_timeout_, force_limit_n_);
  device_.apply_force(c.force.force_n);

  ++counters_.cycles;
  ++counters_.cycles_by_state[static_cast<std::size_t>(c.force.state)];
  const bool fresh_before = last_state_ == ForceState::rendering || last_state_ == ForceState::inactive;
  if (c.force.state == ForceState::stale && fresh_before) ++counters_.stale_events;
  last_state_ = c.force.state;
  return c;
}

void BridgeCore::release() noexcept { device_.apply_force(Eigen::Vector3d::Zero()); }

}  // namespace leadtime::bridge
