#include "shared/protocol/replay_window.hpp"

namespace leadtime::wire {

ReplayVerdict ReplayWindow::check_and_accept(std::uint64_t sequence) noexcept {
  if (empty_) {
    empty_ = false;
    newest_ = sequence;
    set(sequence);
    return ReplayVerdict::fresh;
  }
  if (sequence > newest_) {
    // Slide up: the numbers skipped over enter the window unseen.
    if (sequence - newest_ >= window_size) {
      seen_.fill(0);
    } else {
      for (std::uint64_t s = newest_ + 1; s < sequence; ++s) clear(s);
    }
    newest_ = sequence;
    set(sequence);
    return ReplayVerdict::fresh;
  }
  if (newest_ - sequence >= window_size) return ReplayVerdict::too_old;
  if (test(sequence)) return ReplayVerdict::replayed;
  set(sequence);
  return ReplayVerdict::fresh;
}

void ReplayWindow::reset() noexcept {
  seen_.fill(0);
  newest_ = 0;
  empty_ = true;
}

bool ReplayWindow::test(std::uint64_t sequence) const noexcept {
  const std::uint64_t bit = sequence % window_size;
  return (seen_[bit / word_bits] >> (bit % word_bits)) & 1U;
}

void ReplayWindow::set(std::uint64_t sequence) noexcept {
  const std::uint64_t bit = sequence % window_size;
  seen_[bit / word_bits] |= std::uint64_t{1} << (bit % word_bits);
}

void ReplayWindow::clear(std::uint64_t sequence) noexcept {
  const std::uint64_t bit = sequence % window_size;
  seen_[bit / word_bits] &= ~(std::uint64_t{1} << (bit % word_bits));
}

}  // namespace leadtime::wire
