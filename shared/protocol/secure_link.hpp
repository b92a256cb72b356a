#pragma once

// The boundary where datagrams enter and leave a program
// (docs/wire-protocol.md): a received datagram is acted on only if it is well
// formed, signed with the key of the handshake it is bound to, for the
// session and binding the receiver holds, and not seen before; every refusal
// is counted by reason. The handshake itself is link_initiator.hpp (the
// server's side) and link_responder.hpp (the agent's).

#include <array>
#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "shared/protocol/link_key.hpp"
#include "shared/protocol/replay_window.hpp"
#include "shared/protocol/signing.hpp"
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
  wrong_session,      // authentic, but for another session than the bound one
  replayed,           // sequence number already accepted
  too_old,            // sequence number below the replay window
  no_handshake,       // bound to a handshake, but the receiver has none (made or under way)
  unbound,            // of a handshake the receiver does not hold: recorded before it started, or an earlier one's
  wrong_nonce,        // a welcome that answers no hello this receiver is waiting on
  wrong_peer,         // from another address than the one the handshake was made with
  expired,            // authentic, but a command whose execution time is more than the watchdog grace past
};
inline constexpr std::size_t receive_verdict_count = 21;

// Counter names: "ok", "truncated", ..., "unsigned", "forged", "replayed", "too_old", ..., "expired".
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

// Decodes `bytes` and finds its tag: ok, a decode error, unsigned_datagram
// or bad_tag_size. `tag` is then a view into `bytes`.
[[nodiscard]] ReceiveVerdict open_framing(std::span<const std::byte> bytes, Datagram& out,
                                          std::span<const std::byte>& tag) noexcept;

// The datagrams of one binding: one key, one session, one binding number and
// its replay window.
class SecureReceiver {
 public:
  // `key`'s bytes must outlive the receiver (or its next rebind).
  SecureReceiver(KeyView key, std::uint32_t session_id, std::uint32_t binding = 0) noexcept;
  SecureReceiver(const LinkKey& key, std::uint32_t session_id) noexcept : SecureReceiver(key.bytes(), session_id) {}

  // Decodes, checks the binding, authenticates, checks the session and the
  // replay window, in that order, and counts the verdict. Act on `out` only
  // if this returns ok; a datagram that is not authentic never moves the window.
  [[nodiscard]] ReceiveVerdict open(std::span<const std::byte> bytes, Datagram& out) noexcept;
  // The same without counting (for a receiver that counts on its own).
  [[nodiscard]] ReceiveVerdict check(std::span<const std::byte> bytes, Datagram& out) noexcept;
  // The checks after decoding, for a datagram open_framing() already decoded
  // into `h`: `signed_part` is the datagram without its `tag`.
  [[nodiscard]] ReceiveVerdict check_framed(std::span<const std::byte> signed_part, std::span<const std::byte> tag,
                                            const Header& h) noexcept;

  // A new binding: its key, session and number, and a fresh window.
  void rebind(KeyView key, std::uint32_t session_id, std::uint32_t binding) noexcept;
  // Forgets the sequence numbers seen.
  void reset() noexcept { window_.reset(); }

  [[nodiscard]] const ReceiveCounters& counters() const noexcept { return counters_; }

 private:
  KeyView key_;
  std::uint32_t session_id_ = 0;
  std::uint32_t binding_ = 0;
  ReplayWindow window_;
  ReceiveCounters counters_;
};

// How to sign and bind a datagram on its way out.
struct Seal {
  KeyView key;
  std::uint32_t session_id = 0;
  std::uint32_t binding = 0;
};

class SecureSender {
 public:
  explicit SecureSender(KeyView key) noexcept : key_(key) {}
  explicit SecureSender(const LinkKey& key) noexcept : key_(key.bytes()) {}

  // Sets d.header.tag_size to signature_size, encodes `d` into `out` and signs
  // it. Returns the datagram's size, or 0 if it does not fit `out`.
  [[nodiscard]] std::size_t seal(Datagram& d, std::span<std::byte> out) noexcept;

 private:
  KeyView key_;
};

}  // namespace leadtime::wire
