#pragma once

// The server's side of the handshake (docs/wire-protocol.md, "The
// handshake"), one per session: a hello with a fresh nonce of its own, sent
// until the agent's welcome for it comes; the welcome's binding and the
// session key derived from both nonces then sign and bind every datagram
// both ways. A new handshake (begin(), when the link has gone down) keeps
// the old binding's datagrams coming until its welcome arrives. The
// welcome's run number tells an agent restart from a handshake made again
// with the same run.

#include <cstddef>
#include <cstdint>
#include <span>

#include "shared/protocol/link_key.hpp"
#include "shared/protocol/secure_link.hpp"
#include "shared/protocol/signing.hpp"
#include "shared/protocol/wire.hpp"

namespace leadtime::wire {

// What a welcome that completed a handshake said.
struct Bound {
  bool now = false;              // the last open() completed a handshake
  bool agent_restarted = false;  // by another run of the agent than the last handshake's
  bool fresh_session = false;    // the agent starts the session afresh (restarted, or it served another in between)
};

class LinkInitiator {
 public:
  // `key` must outlive the initiator.
  LinkInitiator(const LinkKey& key, std::uint32_t session_id) noexcept;

  // A handshake with a fresh nonce. False when there is no randomness to be had.
  bool begin() noexcept;
  [[nodiscard]] bool handshaking() const noexcept { return handshaking_; }
  [[nodiscard]] Hello hello() const noexcept { return Hello{nonce_}; }
  [[nodiscard]] Seal hello_seal() const noexcept { return Seal{link_key_.bytes(), session_id_, 0}; }

  // Opens one datagram from the agent and counts its verdict. A welcome
  // opens ok (and completes the handshake if it answers the hello under way:
  // bound().now); act on other datagrams only when ok.
  [[nodiscard]] ReceiveVerdict open(std::span<const std::byte> bytes, Datagram& out) noexcept;
  [[nodiscard]] const Bound& bound_event() const noexcept { return event_; }

  [[nodiscard]] bool bound() const noexcept { return bound_; }
  // How this side's datagrams are signed and bound (meaningful once bound).
  [[nodiscard]] Seal seal() const noexcept { return Seal{key_, session_id_, binding_}; }
  [[nodiscard]] std::uint64_t handshakes() const noexcept { return handshakes_; }
  [[nodiscard]] const ReceiveCounters& counters() const noexcept { return counters_; }

 private:
  [[nodiscard]] ReceiveVerdict judge(std::span<const std::byte> bytes, Datagram& out) noexcept;
  [[nodiscard]] ReceiveVerdict take_welcome(std::span<const std::byte> signed_part, std::span<const std::byte> tag,
                                            const Header& h, const Welcome& w) noexcept;

  const LinkKey& link_key_;
  std::uint32_t session_id_;
  bool handshaking_ = false;
  Nonce nonce_{};

  bool bound_ = false;
  std::uint32_t binding_ = 0;
  SessionKey key_{};
  bool any_run_ = false;
  std::uint64_t agent_run_ = 0;
  SecureReceiver receiver_;
  std::uint64_t handshakes_ = 0;
  Bound event_;
  ReceiveCounters counters_;
};

}  // namespace leadtime::wire
