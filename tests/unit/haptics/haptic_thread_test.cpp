#include "server/haptics/haptic_thread.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

namespace leadtime::haptics {
namespace {

using namespace std::chrono_literals;

// The real thread against a link played by this one: every event the link
// sends is taken, and what comes back is whole. Run under ThreadSanitizer too.
TEST(HapticThread, RunsTheLoopOnItsOwnThreadAndTalksOnlyThroughTheChannels) {
  SystemClock clock;
  auto channels = std::make_unique<HapticChannels>();
  HapticLoopParams params;
  HapticLoop loop(params, *channels, nullptr, clock.now(), 100ms);
  HapticThread thread(loop, *channels, clock, HapticThreadOptions{1000.0, 0, "test haptics"});
  thread.start();

  // The link: 300 device samples about 1 ms apart, a command with every
  // fifth, reading predictions and commands as they come. Counted in
  // iterations, not time, so a slow machine only makes it take longer.
  std::uint64_t pushed = 0;
  std::uint64_t predictions = 0;
  std::uint64_t live_commands = 0;
  double last_live_speed = 0.0;
  for (std::uint64_t sequence = 1; sequence <= 300; ++sequence) {
    if (sequence % 5 == 0) {
      PredictorEvent e;
      e.kind = PredictorEvent::Kind::command;
      e.time = clock.now() + 100ms;
      e.command = {1.0, 0.5};
      if (channels->predictor_events.try_push(e)) ++pushed;
    }
    bridge_wire::DeviceFrame f;
    f.sequence = sequence;
    f.position_m = {0.0, 0.05, 0.0};
    f.flags = bridge_wire::device_engaged;
    channels->device.publish(DeviceInput{f, clock.now(), true});
    predict::Prediction p;
    if (channels->prediction.take(p)) {
      ++predictions;
      EXPECT_GT(p.time.count(), 0);
    }
    HandleCommand c;
    if (channels->command.take(c) && c.live) {
      ++live_commands;
      last_live_speed = c.command.speed_mps;
    }
    std::this_thread::sleep_for(1ms);
  }
  // Waits (generously) for the thread to take the rest and to have run a while.
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  LoopStatistics stats;
  while ((channels->predictor_events.size() > 0 || stats.cycles < 100) && std::chrono::steady_clock::now() < deadline) {
    (void)channels->loop.take(stats);
    std::this_thread::sleep_for(5ms);
  }
  thread.stop();

  EXPECT_EQ(channels->predictor_events.size(), 0U) << "every event taken";
  EXPECT_EQ(pushed, 60U) << "the ring never filled";
  EXPECT_GT(predictions, 0U);
  ASSERT_TRUE(channels->loop.take(stats));
  EXPECT_FALSE(stats.running);
  EXPECT_GE(stats.cycles, 100U);
  EXPECT_GE(thread.periods().count(), 99U);
  // The device drove the handle toward its 1 m/s, against the spring to the
  // robot that is still speeding up.
  EXPECT_GT(live_commands, 0U);
  EXPECT_GT(last_live_speed, 0.2);
  EXPECT_LT(last_live_speed, 1.0);
}

TEST(MicrosecondHistogram, QuantilesToTheBinAndTheTrueMaximum) {
  MicrosecondHistogram h;
  for (int i = 0; i < 99; ++i) h.add(1000.2);
  h.add(7000.0);  // beyond the last bin
  EXPECT_EQ(h.count(), 100U);
  EXPECT_DOUBLE_EQ(h.quantile(0.5), 1000.5);
  EXPECT_DOUBLE_EQ(h.quantile(0.99), 1000.5);
  EXPECT_DOUBLE_EQ(h.quantile(1.0), 7000.0);
  EXPECT_DOUBLE_EQ(h.max_us(), 7000.0);
}

}  // namespace
}  // namespace leadtime::haptics
