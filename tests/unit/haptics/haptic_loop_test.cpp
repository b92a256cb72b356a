#include "server/haptics/haptic_loop.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <memory>

#include "server/predict/smith_predictor.hpp"

namespace leadtime::haptics {
namespace {

using namespace std::chrono_literals;
using std::chrono::nanoseconds;

// A haptic loop on a virtual clock, with a device held still at one point and
// the link's side of the channels played by the test: the driving room's
// predictor, fed the handle's commands and publishing its prediction.
struct Rig {
  HapticLoopParams params;
  std::unique_ptr<HapticChannels> channels = std::make_unique<HapticChannels>();
  std::unique_ptr<predict::SmithPredictor> predictor;
  std::unique_ptr<HapticLoop> loop;
  nanoseconds now = 100s;
  nanoseconds tau = 100ms;
  std::uint64_t device_sequence = 0;
  bridge_wire::DeviceFrame device;
  bool device_present = false;

  void start(const ObstacleField* obstacles = nullptr) {
    predict::PredictorParams p;
    p.robot = params.robot;
    predictor = std::make_unique<predict::SmithPredictor>(p);
    predictor->reset(now, tau, drive::State{});
    loop = std::make_unique<HapticLoop>(params, *channels, obstacles, now);
  }

  void hold_device(double x, double y, std::uint32_t buttons = 0, bool engaged = true) {
    device_present = true;
    device.position_m = {x, y, 0.0};
    device.velocity_mps = {};
    device.buttons = buttons;
    device.flags = engaged ? bridge_wire::device_engaged : 0U;
  }

  // Steps 1 ms at a time; a command goes to the predictor every 50 ms, as the link sends them.
  void run(nanoseconds d) {
    const nanoseconds end = now + d;
    while (now < end) {
      now += 1ms;
      if (device_present) {
        device.sequence = ++device_sequence;
        channels->device.publish(DeviceInput{device, now, true});
      }
      HandleCommand c;
      if ((now % 50ms) == 0ns && channels->command.take(c) && c.live) {
        ASSERT_TRUE(predictor->on_command(now + tau, c.command));
      }
      predictor->advance(now);
      channels->prediction.publish(predictor->prediction());
      loop->step(now);
    }
  }
};

TEST(HapticLoop, ForcesTheHandleWithTheNewestPredictionWithoutAnyDevice) {
  Rig r;
  r.start();
  r.run(20ms);
  const auto& last = r.loop->last();
  EXPECT_EQ(last.prediction.time, r.now + r.tau);
  EXPECT_FALSE(last.device_connected);
  HandleCommand c;
  ASSERT_TRUE(r.channels->command.take(c));
  EXPECT_FALSE(c.live);  // nothing drives: the link keeps its own input
}

TEST(HapticLoop, HandleFollowsTheDeviceAndItsCommandDrivesThePrediction) {
  Rig r;
  r.start();
  // 1 m/s straight ahead.
  r.hold_device(0.0, r.params.mapping.speed_scale_m_per_mps * 1.0);
  r.run(200ms);
  const auto early = r.loop->last();
  EXPECT_TRUE(early.device_engaged);
  // The handle is held by the coupling against the spring to the (still standing) robot.
  EXPECT_GT(early.handle_position_m.y(), 0.0);
  EXPECT_LT(early.driving.spring.y(), -1.0);  // it pulls back: the robot is not yet moving
  r.run(4s);
  const auto late = r.loop->last();
  // The robot will be at the commanded speed: the spring has let go (only the weak zero pull remains).
  EXPECT_NEAR(late.command.speed_mps, late.prediction.simulated.speed_mps, 0.05);
  EXPECT_GT(late.prediction.simulated.speed_mps, 0.7);
  EXPECT_LT(std::abs(late.driving.spring.y()), 0.25 * std::abs(early.driving.spring.y()));
  // Handle and device nearly agree: the coupling carries only the zero pull.
  const double coupling_n = late.coupling_on_handle_n.norm();
  EXPECT_NEAR(coupling_n, std::abs(late.driving.zero_pull.y() + late.driving.spring.y()), 0.05);
  bridge_wire::HandleFrame h;
  ASSERT_TRUE(r.channels->handle.take(h));
  EXPECT_EQ(h.device_sequence, r.device_sequence);
  EXPECT_TRUE(h.flags & bridge_wire::handle_active);
  EXPECT_NEAR(h.position_m.y, late.handle_position_m.y(), 1e-12);
}

TEST(HapticLoop, ADisengagedDeviceNeitherDrivesNorIsCoupled) {
  Rig r;
  r.start();
  r.hold_device(0.0, 0.05, 0, false);
  r.run(300ms);
  const auto& last = r.loop->last();
  EXPECT_TRUE(last.device_connected);
  EXPECT_FALSE(last.device_engaged);
  EXPECT_EQ(last.coupling_on_handle_n.norm(), 0.0);
  // The free handle settles at the standing robot's point.
  EXPECT_NEAR(last.handle_position_m.y(), 0.0, 1e-3);
  HandleCommand c;
  ASSERT_TRUE(r.channels->command.take(c));
  EXPECT_FALSE(c.live);
}

TEST(HapticLoop, ASilentBridgeCountsAsGoneAfterTheDeviceTimeout) {
  Rig r;
  r.start();
  r.hold_device(0.0, 0.05);
  r.run(50ms);
  EXPECT_TRUE(r.loop->last().device_connected);
  r.device_present = false;
  r.run(r.params.device_timeout - 1ms);
  EXPECT_TRUE(r.loop->last().device_connected);
  r.run(2ms);
  EXPECT_FALSE(r.loop->last().device_connected);
  bridge_wire::HandleFrame h;
  ASSERT_TRUE(r.channels->handle.take(h));
  EXPECT_FALSE(h.flags & bridge_wire::handle_active);
}

TEST(HapticLoop, RotateModeOnlyFromStandstillAndThenTurnsOnTheSpot) {
  Rig r;
  r.start();
  const std::uint32_t rotate = 1U << r.params.rotate_button;
  // Driving at 1 m/s, the button does nothing.
  r.hold_device(0.0, 0.05);
  r.run(3s);
  r.hold_device(0.0, 0.05, rotate);
  r.run(100ms);
  EXPECT_FALSE(r.loop->last().rotate_mode);
  // Stopped, it does: handle left is a left turn on the spot.
  r.hold_device(0.0, 0.0);
  r.run(3s);
  ASSERT_LT(std::abs(r.loop->last().prediction.simulated.speed_mps), 0.01);
  r.hold_device(-0.02, 0.0, rotate);
  r.run(2s);
  const auto& last = r.loop->last();
  EXPECT_TRUE(last.rotate_mode);
  EXPECT_EQ(last.command.mode, drive::Command::Mode::spin);
  EXPECT_GT(last.command.turn_rate_radps, 0.5);
  EXPECT_GT(last.prediction.simulated.turn_rate_radps, 0.5);
  EXPECT_EQ(last.prediction.simulated.speed_mps, 0.0);
  // Letting go of the button leaves rotate mode.
  r.hold_device(0.0, 0.0);
  r.run(10ms);
  EXPECT_FALSE(r.loop->last().rotate_mode);
}

}  // namespace
}  // namespace leadtime::haptics

#include "server/haptics/obstacle_field.hpp"
#include "shared/world/collision_world.hpp"
#include "shared/world/world_map.hpp"

namespace leadtime::haptics {
namespace {

// A driving study's "no_forces" block turns the obstacle force off through
// the channels; the spring and damping laws stay.
TEST(HapticLoopObstacleSwitch, TheObstacleForceGoesOffAndOnWithItsChannelFlag) {
  // A wall 0.45 m ahead of the robot at the origin (0.2 m beyond its disc): pushing the handle forward asks for a speed it could not stop from.
  const world::CollisionWorld hall(
      world::parse_world_map("leadtime-map 1\nroom hall -2 -5 0.45 -5 0.45 5 -2 5\n", "wall.map"), 0.25);
  const ObstacleField field(hall, ObstacleFieldParams{});
  Rig rig;
  rig.start(&field);
  rig.hold_device(0.0, 0.06);
  rig.run(200ms);
  const CycleResult on = rig.loop->last();
  ASSERT_GT(on.collision_points, 0u);
  EXPECT_LT(on.obstacle_n.y(), -0.05);  // pushed back, away from the wall
  rig.channels->obstacle_forces.store(false);
  rig.run(20ms);
  EXPECT_EQ(rig.loop->last().collision_points, 0u);
  EXPECT_EQ(rig.loop->last().obstacle_n.norm(), 0.0);
  rig.channels->obstacle_forces.store(true);
  rig.run(20ms);
  EXPECT_GT(rig.loop->last().collision_points, 0u);
  EXPECT_LT(rig.loop->last().obstacle_n.y(), -0.05);
}

}  // namespace
}  // namespace leadtime::haptics
