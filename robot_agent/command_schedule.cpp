#include "robot_agent/command_schedule.hpp"

#include <algorithm>

namespace leadtime::agent {

Admission CommandSchedule::admit(const TimedCommand& c, std::chrono::nanoseconds now) noexcept {
  if (executed_any_ && c.sequence <= executed_sequence_) return Admission::stale;
  const auto at = std::lower_bound(queue_.begin(), queue_.begin() + static_cast<std::ptrdiff_t>(size_), c.sequence,
                                   [](const TimedCommand& held, std::uint64_t seq) { return held.sequence < seq; });
  if (at != queue_.begin() + static_cast<std::ptrdiff_t>(size_) && at->sequence == c.sequence) {
    return Admission::duplicate;
  }
  // Compared this way round so a hostile exec_time cannot overflow.
  if (c.exec_time > now && c.exec_time > now + max_hold_) return Admission::too_far_ahead;
  if (size_ == queue_limit) return Admission::queue_full;
  std::move_backward(at, queue_.begin() + static_cast<std::ptrdiff_t>(size_),
                     queue_.begin() + static_cast<std::ptrdiff_t>(size_ + 1));
  *at = c;
  ++size_;
  return c.exec_time <= now ? Admission::late : Admission::held;
}

std::optional<TimedCommand> CommandSchedule::take_due(std::chrono::nanoseconds now) noexcept {
  // Execution times normally grow with the sequence, but τv may shrink: take
  // the newest due one and drop everything older.
  std::size_t due = size_;
  for (std::size_t i = size_; i-- > 0;) {
    if (queue_[i].exec_time <= now) {
      due = i;
      break;
    }
  }
  if (due == size_) return std::nullopt;
  const TimedCommand result = queue_[due];
  std::copy(queue_.begin() + static_cast<std::ptrdiff_t>(due + 1), queue_.begin() + static_cast<std::ptrdiff_t>(size_),
            queue_.begin());
  size_ -= due + 1;
  executed_sequence_ = result.sequence;
  executed_any_ = true;
  return result;
}

Admission ArmCommandSchedule::admit(const TimedArmCommand& c) noexcept {
  if (any_ && c.sequence <= newest_sequence_) return Admission::stale;
  if (size_ == queue_limit) return Admission::queue_full;
  any_ = true;
  newest_sequence_ = c.sequence;
  std::size_t at = size_;
  while (at > 0 && queue_[at - 1].exec_time > c.exec_time) {
    queue_[at] = queue_[at - 1];
    --at;
  }
  queue_[at] = c;
  ++size_;
  return Admission::held;
}

std::span<const TimedArmCommand> ArmCommandSchedule::due(std::chrono::nanoseconds now) const noexcept {
  std::size_t n = 0;
  while (n < size_ && queue_[n].exec_time <= now) ++n;
  return {queue_.data(), n};
}

void ArmCommandSchedule::pop(std::size_t n) noexcept {
  n = std::min(n, size_);
  if (n == 0) return;
  std::copy(queue_.begin() + static_cast<std::ptrdiff_t>(n), queue_.begin() + static_cast<std::ptrdiff_t>(size_),
            queue_.begin());
  size_ -= n;
}

void ArmCommandSchedule::shift(std::chrono::nanoseconds by) noexcept {
  for (std::size_t i = 0; i < size_; ++i) queue_[i].exec_time += by;
}

}  // namespace leadtime::agent
