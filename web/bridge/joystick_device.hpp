#pragma once

// The `joystick` backend: an SDL2 game controller (Xbox/PlayStation-style
// pad, or anything SDL has a mapping for) as a position input device.
//   left stick x       → handle x (right +), across the workspace
//   left stick y       → handle y (pushed away from you +)
//   triggers R − L     → handle z (up +)
//   buttons            → bit i = SDL_GameControllerButton i: 0 A, 1 B, 2 X,
//                        3 Y, 4 back, 5 guide, 6 start, 7 left stick,
//                        8 right stick, 9 LB, 10 RB, 11–14 d-pad up, down,
//                        left, right, 15 misc, 16–19 paddles, 20 touchpad
//   A held             → engaged (the dead-man switch)
//   B                  → the server's rotate-on-the-spot mode button (§3.5)
// Velocity is the position's derivative, low-pass filtered (a pad reports at
// 100–250 Hz, the loop samples at 1 kHz). A pad cannot push back: the force
// is shown only as rumble of intensity |F|/force_limit — a crude cue, not
// force feedback.
//
// Runs headless: only SDL's joystick and game-controller subsystems start,
// no video, no event queue; SDL_GameControllerUpdate() polls the pad once per
// read(). SDL's calls take its joystick lock briefly (the device's own I/O).

#include <chrono>
#include <cstdint>

#include "web/bridge/device.hpp"

struct _SDL_GameController;  // SDL's own opaque type; SDL.h stays out of this header

namespace leadtime::bridge {

struct JoystickParams {
  int index = 0;  // SDL device index (--joystick-index)
  Workspace workspace;
  double force_limit_n = 5.0;        // only scales the rumble: |F| = limit is full rumble
  double dead_zone = 0.08;           // fraction of the stick's travel read as centred
  double velocity_cutoff_hz = 15.0;  // of the differentiating filter
  std::chrono::milliseconds rumble_refresh{100};
};

class JoystickDevice final : public HapticDevice {
 public:
  static constexpr std::uint32_t engage_button = 0;  // A
  static constexpr std::uint32_t rotate_button = 1;  // B

  // Starts SDL's game-controller subsystem and opens controller `index`.
  // Throws leadtime::Error when SDL cannot start, no controller is there, or
  // the joystick at `index` has no game-controller mapping.
  explicit JoystickDevice(JoystickParams params);
  ~JoystickDevice() override;
  JoystickDevice(const JoystickDevice&) = delete;
  JoystickDevice& operator=(const JoystickDevice&) = delete;

  [[nodiscard]] const DeviceInfo& info() const noexcept override { return info_; }
  [[nodiscard]] DeviceState read(std::chrono::nanoseconds now) noexcept override;
  void apply_force(const Eigen::Vector3d& force_n) noexcept override;

  // The last rumble strength asked of SDL, 0..65535 (both motors).
  [[nodiscard]] std::uint16_t rumble_level() const noexcept { return rumble_level_; }

 private:
  [[nodiscard]] double stick(int axis, bool invert) const noexcept;
  [[nodiscard]] double trigger(int axis) const noexcept;

  JoystickParams params_;
  DeviceInfo info_;
  _SDL_GameController* controller_ = nullptr;
  bool started_ = false;
  std::chrono::nanoseconds last_read_{0};
  Eigen::Vector3d position_m_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_mps_ = Eigen::Vector3d::Zero();
  std::uint16_t rumble_level_ = 0;
  std::chrono::nanoseconds rumble_sent_{0};
};

}  // namespace leadtime::bridge
