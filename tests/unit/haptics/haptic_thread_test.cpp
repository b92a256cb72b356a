#include "server/haptics/haptic_thread.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <memory>
#include <thread>

#include "server/predict/smith_predictor.hpp"

namespace leadtime::haptics {
namespace {

using namespace std::chrono_literals;

// The real thread against a link played by this one (the driving room's
// predictor publishing its prediction, the recorder draining the samples):
// every sample the thread hands over is taken, and what comes back is whole.
// Run under ThreadSanitizer too.
TEST(HapticThread, RunsTheLoopOnItsOwnThreadAndTalksOnlyThroughTheChannels) {
  SystemClock clock;
  auto channels = std::make_unique<HapticChannels>();
  HapticLoopParams params;
  HapticLoop loop(params, *channels, nullptr, clock.now());
  predict::PredictorParams predictor_params;
  predictor_params.robot = params.robot;
  auto predictor = std::make_unique<predict::SmithPredictor>(predictor_params);
  predictor->reset(clock.now(), 100ms, drive::State{});
  HapticThread thread(loop, *channels, clock, HapticThreadOptions{1000.0, 0, "test haptics"});
  thread.start();

  // The link: 300 device samples about 1 ms apart, a command to the
  // predictor with every fifth, its prediction published with each, and
  // the samples and commands read as they come. Counted in iterations, not
  // time, so a slow machine only makes it take longer.
  std::uint64_t pushed = 0;
  std::uint64_t samples = 0;
  std::uint64_t live_commands = 0;
  double last_live_speed = 0.0;
  const auto drain_samples = [&] {
    HapticSample sample;
    while (channels->samples.try_pop(sample)) {
      ++samples;
      EXPECT_GT(sample.time.count(), 0);
    }
  };
  for (std::uint64_t sequence = 1; sequence <= 300; ++sequence) {
    if (sequence % 5 == 0 && predictor->on_command(clock.now() + 100ms, {1.0, 0.5})) ++pushed;
    predictor->advance(clock.now());
    channels->prediction.publish(predictor->prediction());
    bridge_wire::DeviceFrame f;
    f.sequence = sequence;
    f.position_m = {0.0, 0.05, 0.0};
    f.flags = bridge_wire::device_engaged;
    channels->device.publish(DeviceInput{f, clock.now(), true});
    drain_samples();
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
  while (stats.cycles < 100 && std::chrono::steady_clock::now() < deadline) {
    (void)channels->loop.take(stats);
    drain_samples();
    std::this_thread::sleep_for(5ms);
  }
  thread.stop();
  drain_samples();

  EXPECT_EQ(channels->samples.size(), 0U) << "every sample taken";
  EXPECT_EQ(channels->samples_dropped.load(), 0U) << "the ring never filled";
  EXPECT_GT(samples, 0U);
  EXPECT_EQ(pushed, 60U) << "the predictor took every command";
  EXPECT_GT(loop.last().prediction.time.count(), 0) << "the loop forced the handle with a published prediction";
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

TEST(LoopHistogram, QuantilesToTheBinAndTheTrueMaximum) {
  LoopHistogram h;
  for (int i = 0; i < 99; ++i) h.add(1000200ns);
  h.add(7000us);  // beyond the last bin
  EXPECT_EQ(h.count(), 100U);
  EXPECT_DOUBLE_EQ(in_us(h.percentile(0.5)), 1000.5);
  EXPECT_DOUBLE_EQ(in_us(h.percentile(0.99)), 1000.5);
  EXPECT_DOUBLE_EQ(in_us(h.percentile(1.0)), 7000.0);
  EXPECT_DOUBLE_EQ(in_us(h.max()), 7000.0);
}

}  // namespace
}  // namespace leadtime::haptics
