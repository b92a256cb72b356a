#pragma once

// τv, the virtual delay the predictor runs ahead by and every command's
// execution time is set by (thesis §3.1.1): fixed, or adaptive — the 99th
// percentile of the measured one-way delay server → agent plus a margin,
// within bounds, taken whole the first time (before any command is sent) and
// then followed at most max_virtual_delay_rate, so what the operator sees
// never jumps.

#include <chrono>
#include <cstddef>

#include "server/config/server_config.hpp"
#include "shared/core/ring_buffer.hpp"

namespace leadtime::server {

class VirtualDelay {
 public:
  static constexpr std::size_t one_way_window = 128;  // one-way delays kept
  static constexpr std::size_t enough_samples = 16;   // before the percentile means anything

  explicit VirtualDelay(const ServerConfig& config) noexcept;

  // One trip of a time request, which takes the commands' way.
  void on_one_way(std::chrono::nanoseconds delay) noexcept { one_way_.push(delay); }
  // After each time request: the percentile again and, adaptive, the target.
  void adapt() noexcept;
  // Every tick: adaptive τv moves towards its target.
  void slew(std::chrono::nanoseconds now) noexcept;

  [[nodiscard]] std::chrono::nanoseconds current() const noexcept { return current_; }
  // What adaptive τv is moving towards; fixed, τv itself.
  [[nodiscard]] std::chrono::nanoseconds target() const noexcept { return adaptive_ ? target_ : current_; }
  [[nodiscard]] std::chrono::nanoseconds one_way_p99() const noexcept { return one_way_p99_; }
  [[nodiscard]] bool adaptive() const noexcept { return adaptive_; }
  // Commands may go: fixed τv always, adaptive once it has its first estimate.
  [[nodiscard]] bool known() const noexcept { return !adaptive_ || settled_; }

 private:
  bool adaptive_;
  std::chrono::nanoseconds margin_;
  std::chrono::nanoseconds min_;
  std::chrono::nanoseconds max_;
  double max_rate_;  // [s of τv change per s]
  std::chrono::nanoseconds current_;
  std::chrono::nanoseconds target_{0};
  std::chrono::nanoseconds one_way_p99_{0};
  std::chrono::nanoseconds last_slew_{0};
  bool settled_ = false;
  RingBuffer<std::chrono::nanoseconds, one_way_window> one_way_;
};

}  // namespace leadtime::server
