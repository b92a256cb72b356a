#pragma once

// The two ends of the signed link for tests that play one of them
// (docs/wire-protocol.md, "The handshake"): ServerEnd toward a real
// AgentCore (its hello, the agent's welcome, then sealed commands), AgentEnd
// toward a real SessionCore (answers its hellos, seals the reports). Both
// run the protocol's own classes, so a test makes the handshake as the
// programs do.

#include <chrono>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <vector>

#include "robot_agent/agent_core.hpp"
#include "shared/protocol/link_initiator.hpp"
#include "shared/protocol/link_responder.hpp"
#include "shared/protocol/outbox.hpp"

namespace leadtime::testing {

// The address a test's server sends from (127.0.0.1:7000, IPv4-mapped).
inline wire::PeerAddress server_address(std::uint16_t port = 7000) {
  wire::PeerAddress a;
  a.address[10] = a.address[11] = 0xff;
  a.address[12] = 127;
  a.address[15] = 1;
  a.port = port;
  return a;
}

class ServerEnd {
 public:
  ServerEnd(const wire::LinkKey& key, std::uint32_t session_id, wire::PeerAddress from = server_address())
      : initiator_(key, session_id), from_(from) {
    if (!initiator_.begin()) throw std::runtime_error("server end: no random bytes");
  }

  // The hello to `agent` at `now`, its welcome back, and a time request that
  // completes the handshake at the agent (its reply taken): both ends are
  // bound from then on, and the agent's outbox is empty.
  void handshake(agent::AgentCore& agent, std::chrono::nanoseconds now) {
    (void)outbox_.push(initiator_.hello_seal(), now, initiator_.hello());
    outbox_.drain([&](std::span<const std::byte> b) { (void)agent.on_datagram(now, b, from_); });
    wire::Datagram d;
    if (initiator_.open(agent.reply(), d) != wire::ReceiveVerdict::ok || !initiator_.bound()) {
      throw std::runtime_error("server end: the agent did not welcome the hello");
    }
    (void)push(now, wire::TimeRequest{});
    deliver(agent, now);
    agent.drain([&](std::span<const std::byte> b) { (void)initiator_.open(b, d); });
    if (agent.peer() == nullptr) throw std::runtime_error("server end: the agent did not complete the handshake");
  }

  bool push(std::chrono::nanoseconds now, const wire::Payload& p) { return outbox_.push(initiator_.seal(), now, p); }
  template <typename F>
  void drain(F&& f) {
    outbox_.drain(std::forward<F>(f));
  }
  // Hands what is queued to `agent` at `now`, from this end's address.
  void deliver(agent::AgentCore& agent, std::chrono::nanoseconds now) {
    outbox_.drain([&](std::span<const std::byte> b) { (void)agent.on_datagram(now, b, from_); });
  }
  // A datagram from the agent.
  [[nodiscard]] wire::ReceiveVerdict open(std::span<const std::byte> bytes, wire::Datagram& out) {
    return initiator_.open(bytes, out);
  }
  [[nodiscard]] const wire::PeerAddress& address() const noexcept { return from_; }

 private:
  wire::LinkInitiator initiator_;
  wire::Outbox outbox_{1};
  wire::PeerAddress from_;
};

class AgentEnd {
 public:
  explicit AgentEnd(const wire::LinkKey& key, std::chrono::nanoseconds expiry = std::chrono::milliseconds(150))
      : responder_(key, expiry) {}

  // A datagram from the server at `now` (the agent's clock); a hello's welcome goes out with the next drain().
  [[nodiscard]] wire::ReceiveVerdict open(std::chrono::nanoseconds now, std::span<const std::byte> bytes,
                                          wire::Datagram& out) {
    const wire::ReceiveVerdict v = responder_.open(now, bytes, server_address(), out);
    const auto reply = responder_.reply();
    if (!reply.empty()) replies_.emplace_back(reply.begin(), reply.end());
    return v;
  }
  // False before the handshake is made, or when full.
  bool push(std::chrono::nanoseconds now, const wire::Payload& p) {
    return responder_.linked() && outbox_.push(responder_.seal(), now, p);
  }
  template <typename F>
  void drain(F&& f) {
    for (const auto& r : replies_) f(std::span<const std::byte>(r));
    replies_.clear();
    outbox_.drain(std::forward<F>(f));
  }
  [[nodiscard]] bool linked() const noexcept { return responder_.linked(); }

 private:
  wire::LinkResponder responder_;
  wire::Outbox outbox_{1};
  std::vector<std::vector<std::byte>> replies_;
};

}  // namespace leadtime::testing
