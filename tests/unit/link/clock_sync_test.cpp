#include "shared/link/clock_sync.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace leadtime::link {
namespace {

using namespace std::chrono_literals;
using std::chrono::nanoseconds;

// A simulated pair of clocks: agent = server + true_offset; each exchange has
// its own up and down wire delays and a short turnaround at the agent.
struct SimulatedLink {
  nanoseconds true_offset;
  TimeExchange exchange(nanoseconds server_now, nanoseconds up, nanoseconds down) const {
    TimeExchange e;
    e.request_sent = server_now;
    e.request_received = server_now + up + true_offset;
    e.reply_sent = e.request_received + 50us;
    e.reply_received = e.reply_sent - true_offset + down;
    return e;
  }
};

double ms(nanoseconds d) { return std::chrono::duration<double, std::milli>(d).count(); }

TEST(ClockSync, RecoversOffsetsOfPlusMinusFiveSecondsWithSymmetricJitteryDelays) {
  for (const nanoseconds true_offset : {nanoseconds{5s}, nanoseconds{-5s}, nanoseconds{1234567}, nanoseconds{0}}) {
    std::mt19937_64 rng(11);
    std::normal_distribution<double> jitter_ms(0.0, 2.0);
    const SimulatedLink link{true_offset};
    ClockSync sync;
    nanoseconds now = 1'000s;
    for (int i = 0; i < 200; ++i) {
      const auto up = std::chrono::duration_cast<nanoseconds>(
          std::chrono::duration<double, std::milli>(10.0 + std::abs(jitter_ms(rng))));
      const auto down = std::chrono::duration_cast<nanoseconds>(
          std::chrono::duration<double, std::milli>(10.0 + std::abs(jitter_ms(rng))));
      const auto e = link.exchange(now, up, down);
      ASSERT_TRUE(sync.add(e, e.reply_received));
      now += 250ms;
    }
    // The quickest of 64 exchanges has both legs near the 10 ms floor.
    EXPECT_LT(std::abs(ms(sync.offset() - true_offset)), 1.0) << "true offset " << ms(true_offset) << " ms";
    EXPECT_NEAR(ms(sync.to_server(sync.to_agent(77s))), ms(77s), 1e-9);
  }
}

TEST(ClockSync, AsymmetricDelaysBiasTheOffsetByHalfTheAsymmetry) {
  const SimulatedLink link{-5s};
  ClockSync sync;
  nanoseconds now = 10s;
  for (int i = 0; i < 20; ++i) {
    const auto e = link.exchange(now, 100ms, 20ms);
    ASSERT_TRUE(sync.add(e, e.reply_received));
    now += 250ms;
  }
  // Up 100 ms, down 20 ms: the exchange cannot tell, and sees the agent 40 ms later.
  EXPECT_NEAR(ms(sync.offset() - link.true_offset), 40.0, 1e-6);
  EXPECT_NEAR(ms(sync.round_trips().p50), 120.0, 1e-6);
}

TEST(ClockSync, SmallChangesAreSlewedAndLargeOnesStepped) {
  SimulatedLink link{2s};
  ClockSync sync;
  nanoseconds now = 100s;
  auto exchange_for = [&](nanoseconds duration) {
    for (nanoseconds t{0}; t < duration; t += 250ms) {
      const auto e = link.exchange(now, 10ms, 10ms);
      sync.add(e, e.reply_received);
      now += 250ms;
    }
  };
  exchange_for(5s);  // 20 exchanges: past the first 16, which are taken whole
  EXPECT_TRUE(sync.synced());
  EXPECT_NEAR(ms(sync.offset()), 2000.0, 1e-3);

  link.true_offset = 2s + 10ms;  // drift: a small change
  exchange_for(1s);
  const double after_one_second = ms(sync.offset()) - 2000.0;
  EXPECT_GT(after_one_second, 0.0);
  // Never faster than max_slew (2 ms per s): the display must not jump.
  EXPECT_LE(after_one_second, 1000.0 * ClockSync::max_slew * 1.0 + 1e-6);
  exchange_for(8s);
  EXPECT_NEAR(ms(sync.offset()), 2010.0, 1e-3);

  link.true_offset = -3s;  // the agent's clock was set: a step, once confirmed
  {
    // Held back, not taken: such an exchange must not feed anything else either.
    const auto e = link.exchange(now, 10ms, 10ms);
    EXPECT_FALSE(sync.add(e, e.reply_received));
    now += 250ms;
  }
  exchange_for(250ms);
  EXPECT_NEAR(ms(sync.offset()), 2010.0, 1e-3);
  exchange_for(250ms);
  EXPECT_NEAR(ms(sync.offset()), -3000.0, 1e-3);
}

TEST(ClockSync, RefusesExchangesWithNegativeRoundTrip) {
  ClockSync sync;
  TimeExchange bad{10s, 10s, 10s + 5ms, 10s + 1ms};  // replied "before" it was asked, net
  EXPECT_FALSE(sync.add(bad, 10s));
  EXPECT_FALSE(sync.synced());
  EXPECT_EQ(sync.refused(), 1u);
}

TEST(ClockSync, RoundTripPercentilesAndJitter) {
  ClockSync sync;
  const SimulatedLink link{0s};
  nanoseconds now = 1s;
  // Round trips alternate 20 ms and 30 ms (plus the 50 µs turnaround is not counted).
  for (int i = 0; i < 100; ++i) {
    const auto leg = (i % 2 == 0) ? 10ms : 15ms;
    const auto e = link.exchange(now, leg, leg);
    sync.add(e, e.reply_received);
    now += 100ms;
  }
  const auto s = sync.round_trips();
  EXPECT_EQ(s.samples, ClockSync::window);
  EXPECT_NEAR(ms(s.min), 20.0, 1e-6);
  EXPECT_NEAR(ms(s.p50), 20.0, 1e-6);
  EXPECT_NEAR(ms(s.p95), 30.0, 1e-6);
  EXPECT_NEAR(ms(s.p99), 30.0, 1e-6);
  EXPECT_NEAR(ms(s.jitter), 10.0, 1e-6);
}

}  // namespace
}  // namespace leadtime::link
