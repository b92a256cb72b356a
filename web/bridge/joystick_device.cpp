#include "web/bridge/joystick_device.hpp"

#include <SDL2/SDL.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "shared/core/error.hpp"

namespace leadtime::bridge {
namespace {

constexpr double axis_full_scale = 32767.0;
constexpr int rumble_step = 1024;  // smaller changes wait for the refresh

double dead_zoned(double u, double dead_zone) noexcept {
  const double magnitude = std::abs(u);
  if (magnitude <= dead_zone) return 0.0;
  return std::copysign((magnitude - dead_zone) / (1.0 - dead_zone), u);
}

}  // namespace

JoystickDevice::JoystickDevice(JoystickParams params) : params_(std::move(params)) {
  if (!(params_.dead_zone >= 0.0 && params_.dead_zone < 1.0)) throw Error("joystick: dead zone must be in [0, 1)");
  if (!(params_.force_limit_n > 0.0)) throw Error("joystick: force limit must be positive");
  if (!(params_.velocity_cutoff_hz > 0.0)) throw Error("joystick: velocity filter cutoff must be positive");
  // Headless: no window, so no focus; read the pad anyway.
  SDL_SetHint(SDL_HINT_JOYSTICK_ALLOW_BACKGROUND_EVENTS, "1");
  if (SDL_InitSubSystem(SDL_INIT_GAMECONTROLLER) != 0) {
    throw Error(std::string("joystick: SDL could not start its game-controller subsystem: ") + SDL_GetError());
  }
  const int count = SDL_NumJoysticks();
  const auto quit = [] { SDL_QuitSubSystem(SDL_INIT_GAMECONTROLLER); };
  if (count <= 0) {
    quit();
    throw Error("--device joystick: SDL finds no joystick or game controller (is one plugged in, and is "
                "/dev/input/event* readable by this user?)");
  }
  if (params_.index < 0 || params_.index >= count) {
    quit();
    throw Error("--joystick-index " + std::to_string(params_.index) + ": SDL finds " + std::to_string(count) +
                " joystick(s), indices 0.." + std::to_string(count - 1));
  }
  if (SDL_IsGameController(params_.index) != SDL_TRUE) {
    const char* name = SDL_JoystickNameForIndex(params_.index);
    quit();
    throw Error("--joystick-index " + std::to_string(params_.index) + ": '" + (name ? name : "?") +
                "' is a joystick SDL has no game-controller mapping for (give one in SDL_GAMECONTROLLERCONFIG)");
  }
  controller_ = SDL_GameControllerOpen(params_.index);
  if (controller_ == nullptr) {
    const std::string why = SDL_GetError();
    quit();
    throw Error("--joystick-index " + std::to_string(params_.index) + ": SDL could not open it: " + why);
  }
  // Read by polling: nobody drains SDL's event queue, so let nothing fill it.
  SDL_JoystickEventState(SDL_IGNORE);
  SDL_GameControllerEventState(SDL_IGNORE);
  const char* name = SDL_GameControllerName(controller_);
  info_.backend = "joystick";
  info_.model = name ? name : "SDL game controller";
  info_.force_limit_n = params_.force_limit_n;
  info_.workspace = params_.workspace;
  info_.renders_force = false;
  info_.simulated = false;
  position_m_ = params_.workspace.centre_m();
}

JoystickDevice::~JoystickDevice() {
  if (controller_ != nullptr) {
    SDL_GameControllerRumble(controller_, 0, 0, 0);
    SDL_GameControllerClose(controller_);
  }
  SDL_QuitSubSystem(SDL_INIT_GAMECONTROLLER);
}

double JoystickDevice::stick(int axis, bool invert) const noexcept {
  const double raw = SDL_GameControllerGetAxis(controller_, static_cast<SDL_GameControllerAxis>(axis));
  const double u = std::clamp(raw / axis_full_scale, -1.0, 1.0);
  return dead_zoned(invert ? -u : u, params_.dead_zone);
}

double JoystickDevice::trigger(int axis) const noexcept {
  const double raw = SDL_GameControllerGetAxis(controller_, static_cast<SDL_GameControllerAxis>(axis));
  return dead_zoned(std::clamp(raw / axis_full_scale, 0.0, 1.0), params_.dead_zone);
}

DeviceState JoystickDevice::read(std::chrono::nanoseconds now) noexcept {
  SDL_GameControllerUpdate();
  DeviceState s;
  const bool attached = SDL_GameControllerGetAttached(controller_) == SDL_TRUE;
  const Eigen::Vector3d centre = params_.workspace.centre_m();
  const Eigen::Vector3d half = params_.workspace.half_size_m();
  Eigen::Vector3d p = centre;
  if (attached) {
    p.x() += half.x() * stick(SDL_CONTROLLER_AXIS_LEFTX, false);
    p.y() += half.y() * stick(SDL_CONTROLLER_AXIS_LEFTY, true);  // SDL's y grows toward the operator
    p.z() += half.z() * (trigger(SDL_CONTROLLER_AXIS_TRIGGERRIGHT) - trigger(SDL_CONTROLLER_AXIS_TRIGGERLEFT));
    for (int b = 0; b < SDL_CONTROLLER_BUTTON_MAX && b < 32; ++b) {
      if (SDL_GameControllerGetButton(controller_, static_cast<SDL_GameControllerButton>(b)) != 0) {
        s.buttons |= 1U << b;
      }
    }
  }
  if (started_ && now > last_read_) {
    const double dt_s = std::chrono::duration<double>(now - last_read_).count();
    const Eigen::Vector3d raw_velocity = (p - position_m_) / dt_s;
    const double alpha = 1.0 - std::exp(-2.0 * std::numbers::pi * params_.velocity_cutoff_hz * dt_s);
    velocity_mps_ += alpha * (raw_velocity - velocity_mps_);
  }
  started_ = true;
  last_read_ = now;
  position_m_ = p;
  s.position_m = p;
  s.velocity_mps = velocity_mps_;
  s.engaged = attached && (s.buttons & (1U << engage_button)) != 0;
  return s;
}

void JoystickDevice::apply_force(const Eigen::Vector3d& force_n) noexcept {
  const double intensity = std::clamp(force_n.norm() / params_.force_limit_n, 0.0, 1.0);
  const auto level = static_cast<std::uint16_t>(std::lround(intensity * 65535.0));
  const bool changed = std::abs(int{level} - int{rumble_level_}) >= rumble_step || (level == 0) != (rumble_level_ == 0);
  const bool due = level != 0 && last_read_ - rumble_sent_ >= params_.rumble_refresh;
  if (!changed && !due) return;
  // Each request lasts two refreshes, so rumble stops by itself if the bridge does.
  const auto duration_ms = static_cast<Uint32>(2 * params_.rumble_refresh.count());
  SDL_GameControllerRumble(controller_, level, level, level == 0 ? 0 : duration_ms);
  rumble_level_ = level;
  rumble_sent_ = last_read_;
}

}  // namespace leadtime::bridge
