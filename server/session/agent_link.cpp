#include "server/session/agent_link.hpp"

#include <algorithm>

#include "shared/core/error.hpp"

namespace leadtime::server {

using std::chrono::nanoseconds;

namespace {

nanoseconds period_of(double rate_hz) {
  return std::chrono::duration_cast<nanoseconds>(std::chrono::duration<double>(1.0 / rate_hz));
}

// Clock sync runs fast until it has a few exchanges, then settles.
constexpr nanoseconds fast_time_sync_period = std::chrono::milliseconds(50);
constexpr std::size_t fast_time_sync_exchanges = 16;
// A hello is repeated this often until its welcome comes.
constexpr nanoseconds hello_period = std::chrono::milliseconds(200);

}  // namespace

AgentLink::AgentLink(std::uint32_t session_id, const ServerConfig& config, const wire::LinkKey& key,
                     storage::RecordSink& records, nanoseconds start)
    : session_id_(session_id),
      config_(config),
      records_(records),
      initiator_(key, session_id),
      // Numbered from the clock, as the agent's are.
      outbox_(static_cast<std::uint64_t>(std::max(nanoseconds{0}, start).count())),
      delay_(config),
      next_time_request_(start),
      next_hello_(start) {
  if (!initiator_.begin()) throw Error("session " + std::to_string(session_id) + ": no random bytes for a handshake");
}

void AgentLink::send(nanoseconds now, const wire::Payload& payload) {
  // Nothing but hellos before the handshake is made.
  if (initiator_.bound()) (void)outbox_.push(initiator_.seal(), now, payload);
}

void AgentLink::advance(nanoseconds now) {
  delay_.slew(now);
  if (initiator_.handshaking() && now >= next_hello_) {
    (void)outbox_.push(initiator_.hello_seal(), now, initiator_.hello());
    ++stats_.hellos_sent;
    next_hello_ = now + hello_period;
  }
  if (next_hello_ > now + std::chrono::seconds(1)) next_hello_ = now;
  if (initiator_.bound() && now >= next_time_request_) {
    send(now, wire::TimeRequest{});
    ++stats_.time_requests_sent;
    const bool fast = sync_.round_trips().samples < fast_time_sync_exchanges;
    next_time_request_ = now + (fast ? fast_time_sync_period : period_of(config_.time_sync_rate_hz));
    delay_.adapt();
  }
  // A wall clock stepped back must not leave requests waiting for the old future.
  if (next_time_request_ > now + std::chrono::seconds(1)) next_time_request_ = now;
}

void AgentLink::check_up(nanoseconds now) {
  const bool up = any_datagram_ && now - last_datagram_at_ <= config_.link_timeout;
  if (up == up_) return;
  up_ = up;
  // Nothing heard: perhaps the agent restarted and holds no handshake of ours. Make a new one.
  if (!up && !initiator_.handshaking() && initiator_.begin()) next_hello_ = now;
  records_.record(storage::EventRecord{
      session_id_, now, up ? "link_up" : "link_down",
      up ? "" : "nothing from the agent for " + std::to_string(config_.link_timeout.count()) + " ms"});
}

void AgentLink::count_arrival(nanoseconds now, std::uint64_t seq) {
  ++stats_.datagrams_received;
  any_datagram_ = true;
  last_datagram_at_ = now;
  // One sequence covers everything the agent sends in a binding: gaps are losses.
  ++received_since_first_;
  if (counting_from_first_) {
    counting_from_first_ = false;
    first_in_sequence_ = seq;
    newest_in_sequence_ = seq;
  } else if (seq < newest_in_sequence_) {
    ++stats_.out_of_order;
  } else {
    newest_in_sequence_ = seq;
  }
  const std::uint64_t expected = newest_in_sequence_ - first_in_sequence_ + 1;
  stats_.lost_estimate = expected > received_since_first_ ? expected - received_since_first_ : 0;
  stats_.loss_rate = static_cast<double>(stats_.lost_estimate) / static_cast<double>(expected);
  stats_.reorder_rate = static_cast<double>(stats_.out_of_order) / static_cast<double>(stats_.datagrams_received);
}

void AgentLink::on_bound(nanoseconds now, Arrival& a) {
  const wire::Bound& b = initiator_.bound_event();
  ++stats_.handshakes;
  any_datagram_ = true;
  last_datagram_at_ = now;
  // The binding's numbers start where the agent's outbox stands: count loss afresh.
  counting_from_first_ = true;
  received_since_first_ = 0;
  records_.record(storage::EventRecord{session_id_, now, "handshake",
                                       initiator_.handshakes() == 1 ? "the session's first"
                                       : b.agent_restarted          ? "with a new run of the agent"
                                       : b.fresh_session            ? "the agent starts the session afresh"
                                                                    : "with the same run of the agent"});
  if (b.agent_restarted) {
    ++stats_.agent_restarts;
    records_.record(storage::EventRecord{session_id_, now, "agent_restarted",
                                         "its welcome names another run: counting loss and throws afresh"});
  }
  // The first handshake of a session has nothing of the agent's to start afresh from.
  a.agent_fresh = initiator_.handshakes() > 1 && (b.agent_restarted || b.fresh_session);
}

Arrival AgentLink::receive(nanoseconds now, std::span<const std::byte> bytes) {
  Arrival a;
  if (initiator_.open(bytes, a.datagram) != wire::ReceiveVerdict::ok) return a;
  if (std::holds_alternative<wire::Welcome>(a.datagram.payload)) {
    if (initiator_.bound_event().now) on_bound(now, a);
    return a;
  }
  count_arrival(now, a.datagram.header.sequence);
  const auto* reply = std::get_if<wire::TimeReply>(&a.datagram.payload);
  if (reply == nullptr) {
    a.for_room = true;
    return a;
  }
  const wire::Header& h = a.datagram.header;
  records_.record(
      storage::TimeExchangeRecord{session_id_, reply->request_sent, reply->request_received, h.send_time, now});
  if (sync_.add(link::TimeExchange{reply->request_sent, reply->request_received, h.send_time, now}, now)) {
    // The request took the commands' way: its trip is a sample of their delay.
    delay_.on_one_way(sync_.to_server(reply->request_received) - reply->request_sent);
  }
  return a;
}

void AgentLink::fill(nanoseconds, SessionSnapshot& s) const {
  s.link_up = up_;
  if (!up_) {
    s.link_down_reason =
        !any_datagram_ ? "nothing received from the agent yet"
                       : "nothing from the agent for over " + std::to_string(config_.link_timeout.count()) + " ms";
  }
  s.last_datagram_at = last_datagram_at_;
  s.virtual_delay = delay_.current();
  s.adaptive_virtual_delay = delay_.adaptive();
  s.virtual_delay_target = delay_.target();
  s.one_way_p99 = delay_.one_way_p99();
  s.link = stats_;  // the room adds its counters after
  s.link.round_trip = sync_.round_trips();
  s.link.clock_synced = sync_.synced();
  s.link.clock_offset = sync_.offset();
}

}  // namespace leadtime::server
