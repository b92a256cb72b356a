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

  // The link: a command every 5 ms and a device sample every 1 ms for 300 ms,
  // reading predictions as they come.
  std::uint64_t pushed = 0;
  std::uint64_t predictions = 0;
  std::uint64_t sequence = 0;
  std::uint64_t live_commands = 0;
  double last_live_speed = 0.0;
  const auto end = std::chrono::steady_clock::now() + 300ms;
  while (std::chrono::steady_clock::now() < end) {
    PredictorEvent e;
    e.kind = PredictorEvent::Kind::command;
    e.time = clock.now() + 100ms;
    e.command = {1.0, 0.5};
    if (channels->predictor_events.try_push(e)) ++pushed;
    for (int i = 0; i < 5; ++i) {
      bridge_wire::DeviceFrame f;
      f.sequence = ++sequence;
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
  }
  std::this_thread::sleep_for(20ms);  // one last cycle takes what is left
  thread.stop();

  EXPECT_EQ(channels->predictor_events.size(), 0U) << "every event taken";
  EXPECT_GT(pushed, 40U);
  EXPECT_GT(predictions, 40U);
  LoopStatistics stats;
  ASSERT_TRUE(channels->loop.take(stats));
  EXPECT_FALSE(stats.running);
  EXPECT_GT(stats.cycles, 100U);  // 300 ms at 1 kHz, with room for a slow machine
  EXPECT_GT(thread.periods().count(), 100U);
  // The device drove the handle toward its 1 m/s, against the spring to the
  // robot that is still speeding up.
  EXPECT_GT(live_commands, 40U);
  EXPECT_GT(last_live_speed, 0.6);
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
