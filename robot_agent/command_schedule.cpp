#include "robot_agent/command_schedule.hpp"

namespace leadtime::agent {

Admission CommandSchedule::admit(const TimedCommand& c, std::chrono::nanoseconds now) noexcept {
  if (any_ && c.sequence <= newest_sequence_) return Admission::stale;
  // Compared this way round so a hostile exec_time cannot overflow.
  if (c.exec_time > now && c.exec_time > now + max_hold_) return Admission::too_far_ahead;
  if (size_ == queue_limit) return Admission::queue_full;
  queue_[size_++] = c;
  newest_sequence_ = c.sequence;
  any_ = true;
  return c.exec_time <= now ? Admission::late : Admission::held;
}

std::optional<TimedCommand> CommandSchedule::take_due(std::chrono::nanoseconds now) noexcept {
  // Commands arrive in sequence order, and a newer command's execution time is
  // normally later, but τv may shrink: take the newest due one, drop older.
  std::size_t due = size_;
  for (std::size_t i = size_; i-- > 0;) {
    if (queue_[i].exec_time <= now) {
      due = i;
      break;
    }
  }
  if (due == size_) return std::nullopt;
  const TimedCommand result = queue_[due];
  std::size_t kept = 0;
  for (std::size_t i = due + 1; i < size_; ++i) queue_[kept++] = queue_[i];
  size_ = kept;
  return result;
}

}  // namespace leadtime::agent
