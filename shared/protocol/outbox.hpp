#pragma once

// Datagrams a core has sealed and its caller has yet to send: a fixed number
// of slots, numbered, bound and signed on the way in (secure_link.hpp's
// Seal), so a core never allocates or touches a socket.

#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <span>

#include "shared/protocol/secure_link.hpp"
#include "shared/protocol/wire.hpp"

namespace leadtime::wire {

class Outbox {
 public:
  // Enough for a second of catching up at the agent's report rates (45).
  static constexpr std::size_t limit = 64;

  // Sequence numbers start after `first_sequence` (a clock reading: they grow
  // across bindings, and a restarted sender's are never below its last run's).
  explicit Outbox(std::uint64_t first_sequence) noexcept : sequence_(first_sequence) {}

  // Seals `payload` as `seal` says, sent at `now`. False when full.
  bool push(const Seal& seal, std::chrono::nanoseconds now, const Payload& payload) noexcept {
    if (size_ == limit) return false;
    Datagram d;
    d.header.session_id = seal.session_id;
    d.header.binding = seal.binding;
    d.header.sequence = sequence_ + 1;
    d.header.send_time = now;
    d.payload = payload;
    Slot& slot = slots_[size_];
    slot.size = SecureSender(seal.key).seal(d, slot.bytes);
    if (slot.size == 0) return false;
    // Numbered only once sealed: a gap in the numbers means a datagram lost on the way.
    ++sequence_;
    ++size_;
    return true;
  }

  // Hands every queued datagram to f(span<const std::byte>), then empties.
  template <typename F>
  void drain(F&& f) {
    for (std::size_t i = 0; i < size_; ++i) f(std::span<const std::byte>(slots_[i].bytes.data(), slots_[i].size));
    size_ = 0;
  }

  [[nodiscard]] std::uint64_t last_sequence() const noexcept { return sequence_; }

 private:
  struct Slot {
    std::array<std::byte, max_datagram_size> bytes{};
    std::size_t size = 0;
  };
  std::uint64_t sequence_;
  std::array<Slot, limit> slots_{};
  std::size_t size_ = 0;
};

}  // namespace leadtime::wire
