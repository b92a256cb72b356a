#include "server/session/session_core.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <deque>
#include <functional>
#include <numbers>
#include <vector>

#include "robot_agent/agent_core.hpp"
#include "tests/support/closed_loop.hpp"

namespace leadtime {
namespace {

using namespace std::chrono_literals;
using std::chrono::nanoseconds;

using testing::ClosedLoop;

double ms(nanoseconds d) { return std::chrono::duration<double, std::milli>(d).count(); }

server::SessionSnapshot drive_slalom(ClosedLoop& loop, nanoseconds duration) {
  loop.start();
  const nanoseconds t0 = loop.now;
  loop.run(duration, [&] {
    const double t = std::chrono::duration<double>(loop.now - t0).count();
    if ((loop.now - t0) % 50ms == 0ns) loop.input(1.2, 1.2 * std::sin(2.0 * std::numbers::pi * t / 4.0));
  });
  const auto s = loop.session->snapshot(loop.now);
  std::printf("[ figures  ] prediction rms %.4f m over %llu truths; offset %.3f ms; rtt p50 %.1f ms; %d commands\n",
              s.prediction_rms_error_m, static_cast<unsigned long long>(s.prediction_error_samples),
              ms(s.link.clock_offset), ms(s.link.round_trip.p50), loop.records.commands);
  return s;
}

TEST(ClosedLoop, SixtySecondSlalomIsPredictedWithinCentimetresWithTheAgentFiveSecondsAhead) {
  ClosedLoop loop;
  loop.offset = 5s;
  loop.config.virtual_delay = 150ms;
  const auto s = drive_slalom(loop, 60s);
  EXPECT_TRUE(s.link_up);
  EXPECT_TRUE(s.link.clock_synced);
  EXPECT_NEAR(std::chrono::duration<double>(s.link.clock_offset).count(), 5.0, 0.001);
  EXPECT_NEAR(ms(s.link.round_trip.p50), 120.0, 1.0);
  EXPECT_GT(s.prediction_error_samples, 1000u);
  // The default noise model: worn drivetrain, noisy drifting odometry, and
  // laser fixes with 2 cm and 10 mrad noise that the laser channel filters.
  EXPECT_LT(s.prediction_rms_error_m, 0.02);
  // 20 Hz from when the clocks are synchronized (16 exchanges, about a
  // second), every one executed and none late: τv (150 ms) covers the 60 ms link.
  EXPECT_NEAR(static_cast<double>(loop.records.commands), 1180.0, 10.0);
  EXPECT_NEAR(static_cast<double>(loop.agent->counters().commands_executed.load()), loop.records.commands, 3.0);
  EXPECT_EQ(loop.agent->counters().commands_late.load(), 0u);
  EXPECT_DOUBLE_EQ(s.link.late_command_rate, 0.0);
  EXPECT_EQ(loop.agent->receive_counters().refused(), 0u);
  EXPECT_EQ(loop.session->receive_counters().refused(), 0u);
  EXPECT_EQ(s.link.lost_estimate, 0u);
  // The robot really drove the slalom.
  EXPECT_GT(std::hypot(loop.robot->truth().x_m, loop.robot->truth().y_m), 5.0);
}

TEST(ClosedLoop, WithExactLaserFixesThePredictionIsWithinMillimetres) {
  ClosedLoop loop;
  loop.offset = -5s;
  loop.robot_params = agent::SimRobotParams{};
  loop.robot_params.backlash_m = 0.0;
  loop.robot_params.odometry_noise = 0.0;
  loop.robot_params.odometry_scale_error = 0.0;
  loop.robot_params.odometry_heading_drift_radps = 0.0;
  loop.robot_params.laser_noise_m = 0.0;
  loop.robot_params.laser_heading_noise_rad = 0.0;
  const auto s = drive_slalom(loop, 30s);
  // Only the agent's 5 ms control steps against the predictor's 1 ms remain.
  EXPECT_LT(s.prediction_rms_error_m, 0.005);
}

TEST(ClosedLoop, DriftingOdometryAndBacklashAreCorrectedByTheLaser) {
  ClosedLoop loop;
  loop.robot_params.odometry_scale_error = 0.03;
  loop.robot_params.odometry_heading_drift_radps = 0.01;
  loop.robot_params.odometry_noise = 0.02;
  loop.robot_params.backlash_m = 0.002;
  const auto s = drive_slalom(loop, 60s);
  EXPECT_LT(s.prediction_rms_error_m, 0.05);
}

TEST(ClosedLoop, AdaptiveVirtualDelayKeepsLateCommandsUnderOnePercentAndChangesSlowly) {
  ClosedLoop loop;
  loop.config.adaptive_virtual_delay = true;
  loop.up_profile = link::LinkProfile::parse("intercontinental,seed=21");
  loop.down_profile = link::LinkProfile::parse("intercontinental,seed=22");
  loop.start();
  const nanoseconds t0 = loop.now;
  double previous_ms = -1.0;
  double fastest_change_ms_per_s = 0.0;
  loop.run(90s, [&] {
    if ((loop.now - t0) % 50ms == 0ns) loop.input(1.0, 0.5 * std::sin(std::chrono::duration<double>(loop.now - t0).count()));
    if ((loop.now - t0) % 100ms == 0ns) {
      const double v = ms(loop.session->virtual_delay());
      if (previous_ms >= 0 && loop.now - t0 > 3s) fastest_change_ms_per_s = std::max(fastest_change_ms_per_s, std::abs(v - previous_ms) * 10.0);
      previous_ms = v;
    }
  });
  const auto s = loop.session->snapshot(loop.now);
  const double late = static_cast<double>(loop.agent->counters().commands_late.load()) /
                      static_cast<double>(loop.agent->counters().commands_received.load());
  std::printf("[ figures  ] adaptive τv %.1f ms (one-way p99 %.1f ms), late %.2f %%, fastest change %.1f ms/s\n",
              ms(s.virtual_delay), ms(s.one_way_p99), 100.0 * late, fastest_change_ms_per_s);
  // 150 ms ± 30 (normal): the 99th percentile is near 150 + 2.33·30 = 220 ms.
  EXPECT_NEAR(ms(s.one_way_p99), 220.0, 25.0);
  EXPECT_NEAR(ms(s.virtual_delay), ms(s.one_way_p99) + 20.0, 15.0);
  EXPECT_LE(late, 0.01);
  EXPECT_LE(fastest_change_ms_per_s, 1000.0 * loop.config.max_virtual_delay_rate + 0.5);
}

TEST(ClosedLoop, AsymmetricDelaysAndANegativeOffsetStillExecuteEveryCommandInTime) {
  ClosedLoop loop;
  loop.offset = -5s;
  loop.up_profile = link::LinkProfile::parse("delay=100ms");
  loop.down_profile = link::LinkProfile::parse("delay=20ms");
  loop.config.virtual_delay = 200ms;
  loop.start();
  loop.run(20s, [&] {
    if ((loop.now - 1000s) % 50ms == 0ns) loop.input(1.0, 0.5);
  });
  const auto s = loop.session->snapshot(loop.now);
  // The exchange sees half the 80 ms asymmetry as offset: 40 ms.
  EXPECT_NEAR(ms(s.link.clock_offset), -5000.0 + 40.0, 1.0);
  EXPECT_EQ(loop.agent->counters().commands_late.load(), 0u);
  // The commands run 40 ms later than the predictor thinks; the correction takes that up.
  EXPECT_LT(s.prediction_rms_error_m, 0.05);
}

TEST(ClosedLoop, ACutLinkStopsTheRobotInVSquaredOverTwoABrake) {
  ClosedLoop loop;
  loop.config.virtual_delay = 150ms;
  loop.robot_params.drive.brake_decel_mps2 = 1.5;
  loop.start();
  loop.run(4s, [&] { loop.input(1.2, 0.0); });
  ASSERT_NEAR(loop.robot->truth().speed_mps, 1.2, 1e-6);
  loop.up_cut = true;
  double x_at_trigger = NAN;
  double v_at_trigger = NAN;
  loop.run(3s, [&] {
    loop.input(1.2, 0.0);
    if (std::isnan(x_at_trigger) && loop.agent->watchdog_stopped()) {
      x_at_trigger = loop.robot->truth().x_m;
      v_at_trigger = loop.robot->truth().speed_mps;
    }
  });
  ASSERT_FALSE(std::isnan(x_at_trigger)) << "the watchdog never fired";
  const double stop_distance = loop.robot->truth().x_m - x_at_trigger;
  const double expected = v_at_trigger * v_at_trigger / (2.0 * 1.5);
  std::printf("[ figures  ] stopped in %.3f m from %.2f m/s, v^2/2a = %.3f m\n", stop_distance, v_at_trigger, expected);
  EXPECT_NEAR(stop_distance, expected, 0.1 * expected);
  EXPECT_EQ(loop.robot->truth().speed_mps, 0.0);
  EXPECT_EQ(loop.agent->counters().watchdog_stops.load(), 1u);
  // The agent says so, and the server sees it.
  EXPECT_TRUE(loop.session->snapshot(loop.now).link.watchdog_stop);
}

}  // namespace
}  // namespace leadtime
