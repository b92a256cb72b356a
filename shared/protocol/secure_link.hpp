#pragma once

// The boundary where datagrams enter and leave a program (docs/wire-protocol.md): a received datagram is acted on only if it is
// well formed, signed with the link key, for the session the receiver
// follows, and not seen before; every refusal is counted by reason.

#include <array>
#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "shared/protocol/link_key.hpp"
#include "shared/protocol/replay_window.hpp"
#include "shared/protocol/wire.hpp"

namespace leadtime::wire {

// What became of a received datagram. The values up to non_finite_value are
// wire::DecodeError's own, in its order.
enum class ReceiveVerdict : std::uint8_t {
  ok = 0,
  truncated,
  oversized,
  bad_magic,
  bad_version,
  unknown_type,
  bad_payload_size,
  trailing_bytes,
  bad_reserved,
  bad_tag_size,  // longer than max_tag_size, or present but not signature_size
  non_finite_value,
  unsigned_datagram,  // no tag at all
  forged,             // tag does not match: wrong key or altered bytes
  wrong_session,      // authentic, but for another session than the pinned one
  stale_session,      // authentic, another session, but sent before the newest accepted datagram
  replayed,           // sequence number already accepted
  too_old,            // sequence number below the replay window
};
inline constexpr std::size_t receive_verdict_count = 17;

// Counter names: "ok", "truncated", ..., "unsigned", "forged", "replayed", "too_old".
[[nodiscard]] std::string_view to_string(ReceiveVerdict v) noexcept;
[[nodiscard]] ReceiveVerdict to_verdict(DecodeError e) noexcept;

// Datagrams accepted and refused, one counter per verdict; written by the
// receiving thread, read by any other (statistics, API).
class ReceiveCounters {
 public:
  void count(ReceiveVerdict v) noexcept {
    counts_[static_cast<std::size_t>(v)].fetch_add(1, std::memory_order_relaxed);
  }
  [[nodiscard]] std::uint64_t get(ReceiveVerdict v) const noexcept {
    return counts_[static_cast<std::size_t>(v)].load(std::memory_order_relaxed);
  }
  [[nodiscard]] std::uint64_t accepted() const noexcept { return get(ReceiveVerdict::ok); }
  // Refused for any reason.
  [[nodiscard]] std::uint64_t refused() const noexcept {
    std::uint64_t sum = 0;
    for (std::size_t i = 1; i < receive_verdict_count; ++i) sum += counts_[i].load(std::memory_order_relaxed);
    return sum;
  }
  // Calls f(name, count) for every refusal reason (not for "ok").
  template <typename F>
  void for_each(F&& f) const {
    for (std::size_t i = 1; i < receive_verdict_count; ++i) {
      f(to_string(static_cast<ReceiveVerdict>(i)), counts_[i].load(std::memory_order_relaxed));
    }
  }

 private:
  std::array<std::atomic<std::uint64_t>, receive_verdict_count> counts_{};
};

class SecureReceiver {
 public:
  // Follows the sessions of its sender (the agent following the server): an
  // authentic datagram of another session switches to it, with a fresh replay
  // window, if it was sent after the newest datagram accepted so far; an
  // older one is stale_session, so recordings of past sessions cannot be
  // replayed by alternating between them.
  explicit SecureReceiver(const LinkKey& key) noexcept;
  // Accepts only `session_id` (the server's side of one session); other
  // sessions are wrong_session and leave the window alone.
  SecureReceiver(const LinkKey& key, std::uint32_t session_id) noexcept;

  // Decodes, authenticates and checks `bytes` for replay, in that order, and
  // counts the verdict. Act on `out` only if this returns ok; a datagram that
  // is not authentic never moves the replay window.
  [[nodiscard]] ReceiveVerdict open(std::span<const std::byte> bytes, Datagram& out) noexcept;

  // Forgets the session and the sequence numbers seen (a pinned receiver keeps its session).
  void reset() noexcept;

  [[nodiscard]] const ReceiveCounters& counters() const noexcept { return counters_; }

 private:
  [[nodiscard]] ReceiveVerdict judge(std::span<const std::byte> bytes, Datagram& out) noexcept;

  const LinkKey& key_;
  bool pinned_ = false;
  bool has_session_ = false;
  std::uint32_t session_id_ = 0;
  // Of any datagram accepted, in the sender's clock.
  std::chrono::nanoseconds newest_send_time_ = std::chrono::nanoseconds::min();
  ReplayWindow window_;
  ReceiveCounters counters_;
};

class SecureSender {
 public:
  explicit SecureSender(const LinkKey& key) noexcept : key_(key) {}

  // Sets d.header.tag_size to signature_size, encodes `d` into `out` and signs
  // it. Returns the datagram's size, or 0 if it does not fit `out`.
  [[nodiscard]] std::size_t seal(Datagram& d, std::span<std::byte> out) noexcept;

 private:
  const LinkKey& key_;
};

}  // namespace leadtime::wire
