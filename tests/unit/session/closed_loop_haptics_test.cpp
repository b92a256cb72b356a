#include "tests/support/closed_loop.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace leadtime::testing {
namespace {

using namespace std::chrono_literals;

// A device held still, its samples arriving each millisecond as the bridge's would.
void hold(ClosedLoop& loop, double x, double y, std::uint32_t buttons) {
  bridge_wire::DeviceFrame f;
  f.position_m = {x, y, 0.0};
  f.buttons = buttons;
  f.flags = bridge_wire::device_engaged;
  static std::uint64_t sequence = 0;
  f.sequence = ++sequence;
  loop.channels->device.publish(haptics::DeviceInput{f, loop.now, true});
}

TEST(ClosedLoopHaptics, TheHandleDrivesTheRobotAndItsRotateModeTurnsItOnTheSpot) {
  ClosedLoop loop;
  loop.start();
  loop.run(2s);  // clock sync
  // Handle at 1 m/s (y = kv v) for 3 s.
  const double kv = loop.config.haptics.mapping.speed_scale_m_per_mps;
  loop.run(3s, [&] { hold(loop, 0.0, kv * 1.0, 0); });
  // A console sending its idle zeros meanwhile does not get a single command in.
  double slowest_command = 10.0;
  int ticks = 0;
  loop.run(1s, [&] {
    hold(loop, 0.0, kv * 1.0, 0);
    if (++ticks % 200 == 0) loop.input(0.0, 0.0);
    slowest_command = std::min(slowest_command, loop.session->snapshot(loop.now).command.speed_mps);
  });
  EXPECT_GT(slowest_command, 0.9);
  auto s = loop.session->snapshot(loop.now);
  EXPECT_EQ(s.input_source, "haptic");
  EXPECT_NEAR(s.command.speed_mps, 1.0, 0.05);
  EXPECT_GT(loop.robot->truth().speed_mps, 0.8);
  // Stop, then hold the rotate button with the handle to the left.
  loop.run(3s, [&] { hold(loop, 0.0, 0.0, 0); });
  const auto stopped = loop.robot->truth();
  ASSERT_LT(std::abs(stopped.speed_mps), 0.01);
  const std::uint32_t rotate = 1U << server::haptic_loop_params(loop.config).rotate_button;
  loop.run(2s, [&] { hold(loop, -0.02, 0.0, rotate); });
  const auto turned = loop.robot->truth();
  s = loop.session->snapshot(loop.now);
  EXPECT_EQ(s.command.mode, drive::Command::Mode::spin);
  // Turned left on the spot: heading grew by more than half a radian, position within a millimetre.
  EXPECT_GT(drive::wrap_angle(turned.heading_rad - stopped.heading_rad), 0.5);
  EXPECT_NEAR(turned.x_m, stopped.x_m, 1e-3);
  EXPECT_NEAR(turned.y_m, stopped.y_m, 1e-3);
  // And the prediction shows the same turn τv ahead.
  EXPECT_GT(s.prediction.simulated.turn_rate_radps, 0.5);
  // Every cycle with the device was recorded, the turn on the spot as such.
  EXPECT_EQ(loop.records.haptic_samples, 9000);
  EXPECT_EQ(loop.channels->samples_dropped.load(), 0U);
  EXPECT_GT(loop.records.spin_samples, 1500);
  EXPECT_GT(loop.records.spin_commands, 30);
  // The bridge goes silent: within its timeout and one command period the robot is told to stop.
  loop.run(100ms);
  s = loop.session->snapshot(loop.now);
  EXPECT_EQ(s.command.mode, drive::Command::Mode::arc);
  EXPECT_EQ(s.command.speed_mps, 0.0);
  EXPECT_EQ(s.command.turn_rate_radps, 0.0);
}

TEST(ClosedLoopHaptics, AnEngagedDeviceKeepsTheCommandEvenWhenItsNewestCycleIsNotYetIn) {
  ClosedLoop loop;
  loop.start();
  loop.run(2s);
  // The haptic thread published one live command; the console's idle zero
  // arrives after it, and the link's next ticks find nothing newer from the
  // haptics thread (it runs on its own clock): the handle still drives.
  drive::Command go{1.0, 0.0};
  loop.channels->command.publish(haptics::HandleCommand{go, loop.now, true, false, false, {}});
  loop.session->advance(loop.now);
  loop.input(0.0, 0.0);
  for (int i = 0; i < 60; ++i) {
    loop.now += 1ms;
    loop.session->advance(loop.now);
  }
  const auto s = loop.session->snapshot(loop.now);
  EXPECT_EQ(s.input_source, "haptic");
  EXPECT_EQ(s.command.speed_mps, 1.0);
  EXPECT_GT(s.link.commands_sent, 0U);
}

}  // namespace
}  // namespace leadtime::testing
