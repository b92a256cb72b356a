#include "server/session/driving_room.hpp"

#include <gtest/gtest.h>

#include <chrono>

#include "server/session/catching_room.hpp"
#include "tests/support/closed_loop.hpp"

namespace leadtime {
namespace {

using namespace std::chrono_literals;

// The driving room steps the Smith predictor on the link's tick and hands
// the haptic loop the newest prediction, for the instant τv from now.
TEST(DrivingRoom, PublishesItsPredictionTauAheadForTheHapticLoopEveryTick) {
  testing::ClosedLoop loop;
  loop.config.virtual_delay = 100ms;
  loop.start();
  loop.run(20ms);
  predict::Prediction p;
  ASSERT_TRUE(loop.channels->prediction.take(p));
  EXPECT_EQ(p.time, loop.now + 100ms);
  const auto* room = loop.session->room_as<server::DrivingRoom>();
  ASSERT_NE(room, nullptr);
  EXPECT_EQ(room->prediction().time, p.time);
  EXPECT_EQ(loop.session->room_as<server::CatchingRoom>(), nullptr);
}

// While an engaged device drives, a console's input is recorded and not
// obeyed; once the device lets go the robot is commanded to stop at once.
TEST(DrivingRoom, AnEngagedDeviceSilencesTheConsoleAndItsReleaseStopsTheRobot) {
  testing::ClosedLoop loop;
  loop.start();
  loop.run(2s);  // clocks synchronised, commands flowing
  bridge_wire::DeviceFrame device;
  device.position_m = {0.0, 0.04, 0.0};  // forward: 0.8 m/s on the handle's mapping
  device.flags = bridge_wire::device_engaged;
  loop.run(500ms, [&] {
    ++device.sequence;
    loop.channels->device.publish(haptics::DeviceInput{device, loop.now, true});
    if (loop.now % 50ms == 0ns) loop.input(-0.5, 0.0);  // a console tries to drive backwards
  });
  auto s = loop.session->snapshot(loop.now);
  EXPECT_EQ(s.input_source, "haptic");
  EXPECT_GT(s.command.speed_mps, 0.1);
  // The device goes silent: after its timeout it no longer drives, and the robot is stopped at once.
  loop.run(100ms);
  s = loop.session->snapshot(loop.now);
  EXPECT_DOUBLE_EQ(s.command.speed_mps, 0.0);
  int released = 0;
  for (const auto& e : loop.records.events) released += e == "input_released";
  EXPECT_EQ(released, 1);
}

}  // namespace
}  // namespace leadtime
