#pragma once

// Clock offset and round-trip time from NTP-style four-timestamp exchanges on
// the command link. The server asks (t1, its clock), the agent stamps arrival
// (t2) and reply (t3) in its clock, the server stamps the reply's arrival (t4):
//   offset θ = ((t2 − t1) + (t3 − t4)) / 2      (agent clock − server clock)
//   delay  δ = (t4 − t1) − (t3 − t2)            (round trip on the wire)
// θ is exact when both directions take equally long; otherwise it is off by
// half the asymmetry, which no exchange of this kind can see.

#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <optional>

#include "shared/core/ring_buffer.hpp"

namespace leadtime::link {

struct TimeExchange {
  std::chrono::nanoseconds request_sent{0};      // t1, server clock
  std::chrono::nanoseconds request_received{0};  // t2, agent clock
  std::chrono::nanoseconds reply_sent{0};        // t3, agent clock
  std::chrono::nanoseconds reply_received{0};    // t4, server clock

  [[nodiscard]] std::chrono::nanoseconds offset() const noexcept {
    return ((request_received - request_sent) + (reply_sent - reply_received)) / 2;
  }
  [[nodiscard]] std::chrono::nanoseconds round_trip() const noexcept {
    return (reply_received - request_sent) - (reply_sent - request_received);
  }
};

struct RoundTripStats {
  std::size_t samples = 0;
  std::chrono::nanoseconds latest{0};
  std::chrono::nanoseconds p50{0};
  std::chrono::nanoseconds p95{0};
  std::chrono::nanoseconds p99{0};
  std::chrono::nanoseconds min{0};
  std::chrono::nanoseconds jitter{0};  // mean |difference| of successive round trips (RFC 3550's idea)
};

class ClockSync {
 public:
  // Exchanges remembered: the offset is the mean over the half of them with
  // the least round trip plus age penalty, the percentiles come from all.
  static constexpr std::size_t window = 64;
  // An old exchange's offset is less certain: clocks drift apart. Its round
  // trip counts this much more per second of age (NTP's dispersion, generous).
  static constexpr double age_penalty = 0.002;  // [s per s]
  // Once synced the offset follows new estimates at most this fast, so what
  // the operator sees never jumps ...
  static constexpr double max_slew = 0.002;  // [s of offset change per s]
  // ... unless exchanges in a row place the agent this far (beyond their own
  // uncertainty) from the applied offset: a clock was stepped, and so is the
  // offset, forgetting the exchanges from before.
  static constexpr std::chrono::milliseconds step_threshold{250};
  static constexpr int step_confirmations = 3;

  // Until this many exchanges are in, each new estimate is taken whole: a
  // first exchange that queued on one leg must not linger for seconds.
  static constexpr std::size_t settle_exchanges = 16;

  // Adds one completed exchange observed at server time `now`. True when it
  // entered the window; false when refused (negative round trip: a clock
  // stepped mid-exchange) or held back as an outlier awaiting confirmation.
  bool add(const TimeExchange& e, std::chrono::nanoseconds now) noexcept;

  // Enough exchanges to act on the offset.
  [[nodiscard]] bool synced() const noexcept { return ring_.size() >= settle_exchanges; }
  // Agent clock minus server clock, as applied now.
  [[nodiscard]] std::chrono::nanoseconds offset() const noexcept { return offset_; }
  // The raw estimate from the window's quickest exchange.
  [[nodiscard]] std::chrono::nanoseconds estimate() const noexcept { return estimate_; }
  [[nodiscard]] std::chrono::nanoseconds to_agent(std::chrono::nanoseconds server_time) const noexcept {
    return server_time + offset_;
  }
  [[nodiscard]] std::chrono::nanoseconds to_server(std::chrono::nanoseconds agent_time) const noexcept {
    return agent_time - offset_;
  }
  [[nodiscard]] RoundTripStats round_trips() const noexcept;
  [[nodiscard]] std::uint64_t refused() const noexcept { return refused_; }

 private:
  RingBuffer<TimeExchange, window> ring_;
  std::uint64_t refused_ = 0;
  std::chrono::nanoseconds offset_{0};
  std::chrono::nanoseconds estimate_{0};
  std::chrono::nanoseconds last_update_{0};
  std::chrono::nanoseconds jitter_sum_{0};
  std::size_t jitter_count_ = 0;
  std::chrono::nanoseconds previous_rtt_{0};
  int outliers_in_a_row_ = 0;
};

}  // namespace leadtime::link
