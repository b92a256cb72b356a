#include "server/session/agent_link.hpp"

#include <algorithm>

namespace leadtime::server {

using std::chrono::nanoseconds;

namespace {

nanoseconds period_of(double rate_hz) {
  return std::chrono::duration_cast<nanoseconds>(std::chrono::duration<double>(1.0 / rate_hz));
}

// Clock sync runs fast until it has a few exchanges, then settles.
constexpr nanoseconds fast_time_sync_period = std::chrono::milliseconds(50);
constexpr std::size_t fast_time_sync_exchanges = 16;
// The agent numbers its datagrams from its clock in ns: a leap of more than
// a million numbers is not loss but a restarted agent.
constexpr std::uint64_t restart_leap = 1'000'000;

}  // namespace

AgentLink::AgentLink(std::uint32_t session_id, const ServerConfig& config, const wire::LinkKey& key,
                     storage::RecordSink& records, nanoseconds start)
    : session_id_(session_id),
      config_(config),
      records_(records),
      receiver_(key, session_id),
      // Numbered from the clock, so a restarted server's numbers still grow
      // past the agent's replay window.
      outbox_(key, static_cast<std::uint64_t>(std::max(nanoseconds{0}, start).count())),
      delay_(config),
      next_time_request_(start) {}

void AgentLink::send(nanoseconds now, const wire::Payload& payload) {
  (void)outbox_.push(session_id_, now, payload);
}

void AgentLink::advance(nanoseconds now) {
  delay_.slew(now);
  if (now >= next_time_request_) {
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
  records_.record(storage::EventRecord{
      session_id_, now, up ? "link_up" : "link_down",
      up ? "" : "nothing from the agent for " + std::to_string(config_.link_timeout.count()) + " ms"});
}

void AgentLink::count_arrival(nanoseconds now, std::uint64_t seq, Arrival& a) {
  ++stats_.datagrams_received;
  // One sequence covers everything the agent sends: gaps are losses.
  if (any_datagram_ && seq > newest_in_sequence_ + restart_leap) {
    ++stats_.agent_restarts;
    records_.record(storage::EventRecord{session_id_, now, "agent_restarted",
                                         "its datagram numbers leapt ahead: counting loss afresh"});
    first_in_sequence_ = seq;
    newest_in_sequence_ = seq;
    received_since_first_ = 0;
    a.agent_restarted = true;
  }
  ++received_since_first_;
  if (!any_datagram_) {
    first_in_sequence_ = seq;
    newest_in_sequence_ = seq;
  } else if (seq < newest_in_sequence_) {
    ++stats_.out_of_order;
  } else {
    newest_in_sequence_ = seq;
  }
  any_datagram_ = true;
  last_datagram_at_ = now;
  const std::uint64_t expected = newest_in_sequence_ - first_in_sequence_ + 1;
  stats_.lost_estimate = expected > received_since_first_ ? expected - received_since_first_ : 0;
  stats_.loss_rate = static_cast<double>(stats_.lost_estimate) / static_cast<double>(expected);
  stats_.reorder_rate = static_cast<double>(stats_.out_of_order) / static_cast<double>(stats_.datagrams_received);
}

Arrival AgentLink::receive(nanoseconds now, std::span<const std::byte> bytes) {
  Arrival a;
  if (receiver_.open(bytes, a.datagram) != wire::ReceiveVerdict::ok) return a;
  count_arrival(now, a.datagram.header.sequence, a);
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
