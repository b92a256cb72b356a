#pragma once

// Which sequence numbers of one sender and session have been accepted, over a
// sliding window below the newest (the anti-replay window of RFC 4303 §3.4.3,
// with 64-bit numbers): late and reordered datagrams inside the window are
// accepted once, repeats never, and anything older is refused unseen.

#include <array>
#include <cstddef>
#include <cstdint>

namespace leadtime::wire {

enum class ReplayVerdict : std::uint8_t {
  fresh,     // not seen before: accepted and marked
  replayed,  // already accepted, inside the window
  too_old,   // window_size or more below the newest accepted
};

class ReplayWindow {
 public:
  // 1024 numbers: 51 s of datagrams at 20 Hz, far more reordering than a link shows.
  static constexpr std::size_t window_size = 1024;

  // Accepts `sequence` if it is fresh. The first number after construction
  // or reset() is always fresh.
  [[nodiscard]] ReplayVerdict check_and_accept(std::uint64_t sequence) noexcept;

  // Forgets everything: for a new session, whose numbers start afresh.
  void reset() noexcept;

 private:
  static constexpr std::size_t word_bits = 64;
  static_assert(window_size % word_bits == 0 && (window_size & (window_size - 1)) == 0);

  [[nodiscard]] bool test(std::uint64_t sequence) const noexcept;
  void set(std::uint64_t sequence) noexcept;
  void clear(std::uint64_t sequence) noexcept;

  // Bit (s mod window_size) says whether s was accepted, for s in (newest_ - window_size, newest_].
  std::array<std::uint64_t, window_size / word_bits> seen_{};
  std::uint64_t newest_ = 0;
  bool empty_ = true;
};

}  // namespace leadtime::wire
