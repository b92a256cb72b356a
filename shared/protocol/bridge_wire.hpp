#pragma once

// The haptic bridge's fast frames, carried as binary WebSocket messages on
// /ws/sessions/{id}/haptics (docs/haptic-bridge.md: the bridge sits on the server's machine
// or LAN, so TCP with TCP_NODELAY carries 1 kHz in both directions; the
// handshake and errors are JSON text messages). Big-endian, fixed size:
//
//   offset size field
//        0    2 magic 0x4C42 ("LB")
//        2    1 version (1)
//        3    1 frame type
//        4    . body (size fixed by the type)
//
// Device frame (bridge → server), one per device cycle:
//   sequence u64, device time i64 [ns, bridge clock], position xyz f64 [m],
//   velocity xyz f64 [m/s], buttons u32, flags u32
// Handle frame (server → bridge), the answer to each device frame:
//   echoed device sequence u64, server time i64 [ns], virtual handle position
//   xyz f64 [m] and velocity xyz f64 [m/s], coupling stiffness f64 [N/m] and
//   damping f64 [N·s/m], environment force xyz f64 [N] (what the handle feels
//   from the force laws, for display), flags u32
//
// Device coordinates: x to the operator's right, y away from the operator, z up.

#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>
#include <variant>

namespace leadtime::bridge_wire {

inline constexpr std::uint16_t magic = 0x4C42;
inline constexpr std::uint8_t version = 1;
inline constexpr std::size_t prefix_size = 4;

struct Vec3 {
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;
};

enum class FrameType : std::uint8_t {
  device = 1,  // bridge → server
  handle = 2,  // server → bridge
};

// Device frame flags.
inline constexpr std::uint32_t device_engaged = 1U << 0;    // the operator holds the dead-man switch / device is enabled
inline constexpr std::uint32_t device_simulated = 1U << 1;  // the device is the `sim` backend

struct DeviceFrame {
  static constexpr FrameType type = FrameType::device;
  static constexpr std::size_t body_size = 8 + 8 + 24 + 24 + 4 + 4;
  std::uint64_t sequence = 0;
  std::chrono::nanoseconds device_time{};
  Vec3 position_m;
  Vec3 velocity_mps;
  std::uint32_t buttons = 0;  // bit i: button i pressed
  std::uint32_t flags = 0;    // device_* bits
};

// Handle frame flags.
inline constexpr std::uint32_t handle_active = 1U << 0;       // render the coupling; if clear, render zero force
inline constexpr std::uint32_t handle_rotate_mode = 1U << 1;  // driving: rotate-on-the-spot mode is on

struct HandleFrame {
  static constexpr FrameType type = FrameType::handle;
  static constexpr std::size_t body_size = 8 + 8 + 24 + 24 + 8 + 8 + 24 + 4;
  std::uint64_t device_sequence = 0;  // of the device frame this answers
  std::chrono::nanoseconds server_time{};
  Vec3 position_m;    // the server's virtual handle
  Vec3 velocity_mps;
  double stiffness_n_per_m = 0.0;
  double damping_n_s_per_m = 0.0;
  Vec3 environment_force_n;
  std::uint32_t flags = 0;  // handle_* bits
};

using Frame = std::variant<DeviceFrame, HandleFrame>;

inline constexpr std::size_t max_frame_size = prefix_size + HandleFrame::body_size;

enum class DecodeError : std::uint8_t {
  ok = 0,
  truncated,        // shorter than the prefix or the type's size
  trailing_bytes,   // longer than the type's size
  bad_magic,
  bad_version,
  unknown_type,
  non_finite_value,
  out_of_range,     // a number no device or handle can have (|position| > 10 m, |velocity| > 100 m/s, negative gains)
};

[[nodiscard]] std::string_view to_string(DecodeError e) noexcept;

// Encodes `f` into `out`; returns the size written, 0 if `out` is too small.
[[nodiscard]] std::size_t encode(const Frame& f, std::span<std::byte> out) noexcept;
[[nodiscard]] DecodeError decode(std::span<const std::byte> in, Frame& out) noexcept;

}  // namespace leadtime::bridge_wire
