#pragma once

// One device cycle of the bridge, free of threads, sockets and clocks, so it
// runs on a virtual clock in tests exactly as on the device loop:
//   read the device → make its DeviceFrame → compute the force → render it.
//
// The force is the virtual coupling of thesis §2.3.1 (Fig. 2.15) evaluated
// here with the FRESH device state and the newest handle frame from the
// server, whose handle position is extrapolated by its velocity over the
// frame's age (measured on this clock from the frame's arrival, as the two
// clocks are not synchronised), then limited to the device's force limit:
//   F = limit(k·(x_h + v_h·age − x_d) + b·(v_h − v_d), F_max)
// It is exactly zero when the device is not engaged, the server is not
// connected, no handle frame has come yet, the newest one is older than the
// stale timeout, or it does not have handle_active set. With the default 5 ms
// timeout at 1 kHz the force is zero at most 6 ms after the last frame; the
// timeout must stay under 10 ms (the force must be gone within 10 ms of the
// server going away).

#include <Eigen/Core>
#include <array>
#include <chrono>
#include <cstdint>
#include <optional>
#include <string_view>

#include "web/bridge/device.hpp"
#include "shared/protocol/bridge_wire.hpp"

namespace leadtime::bridge {

// The newest handle frame, as the network thread hands it over.
struct ReceivedHandle {
  ReceivedHandle() noexcept = default;  // a mailbox value: std::chrono's constructors are not noexcept
  bridge_wire::HandleFrame frame;
  std::chrono::nanoseconds received_at{0};  // on the device loop's clock
  std::uint64_t count = 0;                  // handle frames received so far; 0: none yet
};

// Why the force is what it is.
enum class ForceState : std::uint8_t {
  rendering = 0,  // the coupling force (possibly limited)
  disengaged,     // the device is not engaged (dead-man switch released, device failed)
  disconnected,   // no session with the server
  no_handle,      // connected, but no handle frame yet
  stale,          // the newest handle frame is older than the stale timeout
  inactive,       // the server says not to render (handle_active clear)
};
inline constexpr std::size_t force_state_count = 6;
[[nodiscard]] std::string_view to_string(ForceState s) noexcept;

inline constexpr std::chrono::nanoseconds max_stale_timeout{std::chrono::milliseconds(10)};

struct CoreConfig {
  std::chrono::nanoseconds stale_timeout{std::chrono::milliseconds(5)};
  double force_limit_n = 0.0;  // 0: the device's own; else at most the device's own
};

struct ForceDecision {
  Eigen::Vector3d force_n = Eigen::Vector3d::Zero();
  ForceState state = ForceState::disconnected;
  std::chrono::nanoseconds handle_age{0};  // of the frame used; 0 when there is none
};

// The force law alone.
[[nodiscard]] ForceDecision force_to_render(const DeviceState& device, const ReceivedHandle& handle, bool connected,
                                            std::chrono::nanoseconds now, std::chrono::nanoseconds stale_timeout,
                                            double force_limit_n) noexcept;

struct CoreCounters {
  std::uint64_t cycles = 0;
  std::array<std::uint64_t, force_state_count> cycles_by_state{};  // indexed by ForceState
  std::uint64_t stale_events = 0;    // times a fresh handle went stale while connected
  std::uint64_t handles_seen = 0;    // distinct handle frames used
  std::uint64_t unmatched_handles = 0;  // answered a device frame no longer (or never) remembered
};

struct Cycle {
  bridge_wire::DeviceFrame device_frame;  // to send to the server
  DeviceState device;
  ForceDecision force;
  // Set when this cycle saw a new handle frame answering a device frame it
  // remembers: arrival minus the time that device frame was made.
  std::optional<std::chrono::nanoseconds> round_trip;
};

class BridgeCore {
 public:
  static constexpr std::size_t send_log_size = 1024;  // device frames remembered for round-trip times

  // Throws leadtime::Error when the stale timeout is not in (0, 10 ms) or the
  // force limit is negative, or above the limit of a device that renders force.
  BridgeCore(HapticDevice& device, CoreConfig config);

  // One cycle at `now` (non-decreasing). `newest` is the newest handle frame
  // received (count 0: none yet); `connected` whether the server session is up.
  [[nodiscard]] Cycle step(std::chrono::nanoseconds now, const ReceivedHandle& newest, bool connected) noexcept;

  // Renders zero force (for shutting down).
  void release() noexcept;

  [[nodiscard]] const CoreCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] double force_limit_n() const noexcept { return force_limit_n_; }
  [[nodiscard]] std::chrono::nanoseconds stale_timeout() const noexcept { return stale_timeout_; }
  [[nodiscard]] HapticDevice& device() const noexcept { return device_; }

 private:
  struct Sent {
    std::uint64_t sequence = 0;
    std::chrono::nanoseconds time{0};
  };

  HapticDevice& device_;
  std::chrono::nanoseconds stale_timeout_;
  double force_limit_n_;
  std::uint32_t frame_flags_ = 0;
  std::uint64_t next_sequence_ = 1;
  std::uint64_t last_handle_count_ = 0;
  ForceState last_state_ = ForceState::disconnected;
  std::array<Sent, send_log_size> sent_{};
  CoreCounters counters_;
};

}  // namespace leadtime::bridge
