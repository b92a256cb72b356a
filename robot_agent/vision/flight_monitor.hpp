#pragma once

// When is the ball in flight? From the sequence of triangulated positions
// (50 Hz), a small state machine: waiting → in flight when the ball leaves
// the launcher side of the room faster than a threshold, sustained over a
// few frames; in flight → waiting when it stops being seen, comes to rest
// or passes the arm. Pure: next = step(params, state, time, fix).
//
// Speeds come from the span of the last few fixes, not from neighbouring
// ones: at 6 m the stereo depth of a single fix scatters by centimetres,
// which neighbouring fixes 20 ms apart would turn into metres per second.
// The launch time is where the straight line fitted to the fixes since the
// ball left its resting place passes closest to that place.

#include <Eigen/Core>
#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <optional>

namespace leadtime::vision {

struct FlightParams {
  // Waiting → in flight: `launch_frames` consecutive spans faster than
  // `launch_speed_mps` (launcher throws are 5–9 m/s), carrying the ball
  // `launch_travel_m` from where it rested, on the launcher's side of the room.
  double launch_speed_mps = 2.5;
  int launch_frames = 2;
  int span_fixes = 3;  // fixes a speed is measured over (40 ms at 50 Hz)
  double launch_travel_m = 0.2;
  double launch_zone_min_x_m = 2.0;
  double still_radius_m = 0.06;  // a resting ball's fixes scatter less than this (at 6 m)

  // In flight → waiting: `rest_frames` spans slower than `rest_speed_mps`,
  // unseen for longer than `lost_after` (five frames), or beyond the arm's
  // base plane x = `pass_x_m`.
  double rest_speed_mps = 0.4;
  int rest_frames = 5;
  std::chrono::nanoseconds lost_after{std::chrono::milliseconds(100)};
  double pass_x_m = 0.0;

  double max_speed_mps = 40.0;  // a fix implying more than this is an outlier, ignored
};

enum class FlightPhase : std::uint8_t { waiting, in_flight };

enum class FlightEvent : std::uint8_t { none, throw_started, throw_ended };

enum class FlightEnd : std::uint8_t { none, lost, at_rest, passed_arm };

struct TimedFix {
  std::chrono::nanoseconds time{0};
  Eigen::Vector3d room_p_m = Eigen::Vector3d::Zero();
};

struct FlightState {
  static constexpr std::size_t history_limit = 8;

  FlightPhase phase = FlightPhase::waiting;
  FlightEvent event = FlightEvent::none;    // what this step changed
  FlightEnd last_end = FlightEnd::none;     // why the last flight ended
  std::chrono::nanoseconds throw_start{0};  // estimated launch time of the current (or last) flight
  std::uint32_t throws = 0;                 // flights started so far
  std::uint32_t outliers = 0;               // fixes ignored as implausible jumps

  // The latest fixes, oldest first.
  std::array<TimedFix, history_limit> history{};
  std::size_t history_count = 0;
  int fast_spans = 0;               // consecutive spans above launch speed
  int slow_spans = 0;               // consecutive spans below rest speed
  std::optional<TimedFix> resting;  // where the current fast run began: the resting place

  [[nodiscard]] bool in_flight() const noexcept { return phase == FlightPhase::in_flight; }
  [[nodiscard]] const TimedFix* latest() const noexcept {
    return history_count > 0 ? &history[history_count - 1] : nullptr;
  }
};

// One frame: `fix` is the triangulated ball, or nothing when it was not seen.
[[nodiscard]] FlightState step(const FlightParams& params, const FlightState& state, std::chrono::nanoseconds time,
                               const std::optional<Eigen::Vector3d>& fix) noexcept;

}  // namespace leadtime::vision
