#pragma once

// The artificial delay τa of thesis §3.1.1: each command is held until its
// execution time, so the robot sees every command exactly τv after issue.
// Drive commands may arrive out of order (jitter) or more than once (each
// datagram repeats the last few): the schedule keeps them in sequence order
// and runs each at its time; one already overtaken by a newer executed
// command is stale. Arm commands (catching) come one per datagram: each is
// taken at its time, in execution order.

#include <Eigen/Core>
#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>

#include "shared/models/arm_controller.hpp"
#include "shared/models/diff_drive.hpp"

namespace leadtime::agent {

struct TimedCommand {
  std::uint64_t sequence = 0;
  std::chrono::nanoseconds exec_time{0};
  drive::Command command;
};

struct TimedArmCommand {
  std::uint64_t sequence = 0;
  std::chrono::nanoseconds exec_time{0};
  models::ArmControl control = models::ArmControl::home;
  Eigen::Vector3d base_target_room_m = Eigen::Vector3d::Zero();  // the can's base, room frame [m]
};

enum class Admission : std::uint8_t {
  held,           // waits for its execution time
  late,           // its time had passed on arrival: due at once
  duplicate,      // already held (a repeated copy): nothing to do
  stale,          // a newer command has already been executed: ignored
  too_far_ahead,  // execution time implausibly far in the future: ignored
  queue_full,     // more held commands than queue_limit: ignored
};

class CommandSchedule {
 public:
  // Commands in flight: 200 Hz (the server's highest command rate) times the
  // longest hold (2 s) is 400.
  static constexpr std::size_t queue_limit = 512;

  explicit CommandSchedule(std::chrono::nanoseconds max_hold) noexcept : max_hold_(max_hold) {}

  [[nodiscard]] Admission admit(const TimedCommand& c, std::chrono::nanoseconds now) noexcept;

  // The newest command whose execution time is ≤ now, removing it and every
  // older one; nothing if none is due.
  [[nodiscard]] std::optional<TimedCommand> take_due(std::chrono::nanoseconds now) noexcept;

  [[nodiscard]] std::size_t held() const noexcept { return size_; }

  // Forgets held commands and the sequence executed so far: a new session
  // (with its own sequence numbers) now drives the robot.
  void reset() noexcept {
    size_ = 0;
    executed_sequence_ = 0;
    executed_any_ = false;
  }

 private:
  std::chrono::nanoseconds max_hold_;
  std::array<TimedCommand, queue_limit> queue_{};  // sorted by sequence, oldest first
  std::size_t size_ = 0;
  std::uint64_t executed_sequence_ = 0;
  bool executed_any_ = false;
};

// Held arm commands, in execution order (they nearly always arrive in it).
class ArmCommandSchedule {
 public:
  static constexpr std::size_t queue_limit = 64;  // 1.3 s of commands at 50 Hz

  // held; stale (no newer than the newest scheduled); queue_full.
  [[nodiscard]] Admission admit(const TimedArmCommand& c) noexcept;

  // The held commands whose execution time is ≤ now, in execution order;
  // valid until the next call that changes the schedule.
  [[nodiscard]] std::span<const TimedArmCommand> due(std::chrono::nanoseconds now) const noexcept;
  // Removes the first `n` held commands (those due() returned).
  void pop(std::size_t n) noexcept;

  // The clock was stepped: the held commands keep their delay from now.
  void shift(std::chrono::nanoseconds by) noexcept;
  // A new session: its commands number afresh.
  void reset() noexcept {
    size_ = 0;
    any_ = false;
    newest_sequence_ = 0;
  }
  [[nodiscard]] std::size_t held() const noexcept { return size_; }

 private:
  std::array<TimedArmCommand, queue_limit> queue_{};
  std::size_t size_ = 0;
  std::uint64_t newest_sequence_ = 0;  // newest scheduled
  bool any_ = false;
};

}  // namespace leadtime::agent
