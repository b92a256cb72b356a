#pragma once

// The artificial delay τa of thesis §3.1.1: each command is held until its
// execution time, so the robot sees every command exactly τv after issue.
// Commands may arrive out of order (jitter) or more than once (each datagram
// repeats the last few): the schedule keeps them in sequence order and runs
// each at its time; one already overtaken by a newer executed command is stale.

#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <optional>

#include "shared/models/diff_drive.hpp"

namespace leadtime::agent {

struct TimedCommand {
  std::uint64_t sequence = 0;
  std::chrono::nanoseconds exec_time{0};
  drive::Command command;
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

}  // namespace leadtime::agent
