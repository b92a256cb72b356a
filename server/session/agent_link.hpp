#pragma once

// A session's link to its robot agent, without sockets or timers: the
// handshake (shared/protocol/link_initiator.hpp: hellos until the agent's
// welcome, again whenever the link goes down, so a restarted agent is linked
// again by itself), the datagrams' authentication and replay window,
// the outbox, clock synchronisation (NTP-style exchanges, fast until 16 are in,
// then at time_sync_rate_hz), τv (server/session/virtual_delay.hpp), the
// link's statistics (loss, reordering, agent restarts) and whether it is up.
// The room (server/session/room.hpp) sends its commands through it and gets
// every other authentic datagram from it.

#include <chrono>
#include <cstdint>
#include <span>
#include <string>

#include "server/config/server_config.hpp"
#include "server/session/session_snapshot.hpp"
#include "server/session/virtual_delay.hpp"
#include "server/storage/recorder.hpp"
#include "shared/link/clock_sync.hpp"
#include "shared/protocol/link_initiator.hpp"
#include "shared/protocol/link_key.hpp"
#include "shared/protocol/outbox.hpp"
#include "shared/protocol/secure_link.hpp"
#include "shared/protocol/wire.hpp"

namespace leadtime::server {

// An authentic datagram for the room (time replies stay with the link).
struct Arrival {
  bool for_room = false;
  // A handshake made in which the agent starts the session afresh (a new
  // run of it, or it served another session in between): its numbers, its
  // throws and its odometry begin again.
  bool agent_fresh = false;
  wire::Datagram datagram;
};

class AgentLink {
 public:
  AgentLink(std::uint32_t session_id, const ServerConfig& config, const wire::LinkKey& key,
            storage::RecordSink& records, std::chrono::nanoseconds start);

  [[nodiscard]] Arrival receive(std::chrono::nanoseconds now, std::span<const std::byte> bytes);
  // Time requests when due, and τv's slew.
  void advance(std::chrono::nanoseconds now);
  // Up or down, by when the agent was last heard (after the room's tick).
  void check_up(std::chrono::nanoseconds now);

  void send(std::chrono::nanoseconds now, const wire::Payload& payload);
  template <typename F>
  void drain(F&& f) {
    outbox_.drain(std::forward<F>(f));
  }

  // No motion command before the handshake and the clocks are known, nor
  // (adaptive) before τv is: its execution time would be a guess.
  [[nodiscard]] bool commanding() const noexcept { return initiator_.bound() && sync_.synced() && delay_.known(); }
  [[nodiscard]] std::chrono::nanoseconds virtual_delay() const noexcept { return delay_.current(); }
  [[nodiscard]] const link::ClockSync& clock() const noexcept { return sync_; }
  [[nodiscard]] const wire::ReceiveCounters& receive_counters() const noexcept { return initiator_.counters(); }

  // The link's part of the snapshot: up/down, τv, round trips, loss (first:
  // the room's part follows).
  void fill(std::chrono::nanoseconds now, SessionSnapshot& s) const;

 private:
  void count_arrival(std::chrono::nanoseconds now, std::uint64_t sequence);
  void on_bound(std::chrono::nanoseconds now, Arrival& a);

  std::uint32_t session_id_;
  const ServerConfig& config_;
  storage::RecordSink& records_;
  wire::LinkInitiator initiator_;
  wire::Outbox outbox_;
  link::ClockSync sync_;
  VirtualDelay delay_;
  std::chrono::nanoseconds next_time_request_;
  std::chrono::nanoseconds next_hello_;

  bool up_ = false;
  bool any_datagram_ = false;
  bool counting_from_first_ = true;  // the next datagram starts the loss count (a new binding's numbers)
  std::chrono::nanoseconds last_datagram_at_{0};
  std::uint64_t first_in_sequence_ = 0;
  std::uint64_t newest_in_sequence_ = 0;
  std::uint64_t received_since_first_ = 0;
  LinkStats stats_;
};

}  // namespace leadtime::server
