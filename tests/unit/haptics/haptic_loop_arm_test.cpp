// The haptic loop in a catching room: the handle commands the can's base,
// scaled and turned into the room, and the virtual walls push back on it.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <memory>

#include "server/haptics/haptic_loop.hpp"
#include "server/session/haptic_params.hpp"
#include "shared/models/arm_kinematics.hpp"
#include "tests/support/catching_arm.hpp"

namespace leadtime::haptics {
namespace {

using namespace std::chrono_literals;
using std::chrono::nanoseconds;

models::ArmPlacement catching_arm() { return testing::catching_room_placement(); }

struct ArmRig {
  server::ServerConfig config;
  HapticLoopParams params = server::haptic_loop_params(config, catching_arm());
  std::unique_ptr<HapticChannels> channels = std::make_unique<HapticChannels>();
  std::unique_ptr<HapticLoop> loop = std::make_unique<HapticLoop>(params, *channels, nullptr, 10s);
  nanoseconds now = 10s;
  bridge_wire::DeviceFrame device;

  // Holds the device at `p` (device axes: x right, y away, z up), engaged, for `d`.
  HandleCommand hold(const Eigen::Vector3d& p, nanoseconds d) {
    device.position_m = {p.x(), p.y(), p.z()};
    device.flags = bridge_wire::device_engaged;
    HandleCommand c;
    for (const nanoseconds end = now + d; now < end;) {
      now += 1ms;
      ++device.sequence;
      channels->device.publish(DeviceInput{device, now, true});
      loop->step(now);
      (void)channels->command.take(c);
    }
    return c;
  }
};

Eigen::Vector3d vec(const bridge_wire::Vec3& v) { return {v.x, v.y, v.z}; }

const Eigen::Vector3d home_base(0.45, -0.10, 1.40);  // the can's base at home, room frame

TEST(HapticLoopArm, TheCentredHandlePutsTheCanAtHome) {
  ArmRig r;
  ASSERT_TRUE(r.params.arm.has_value());
  EXPECT_LT((r.params.arm->home_base_m - home_base).norm(), 1e-9);
  const HandleCommand c = r.hold(Eigen::Vector3d::Zero(), 500ms);
  EXPECT_TRUE(c.live);
  EXPECT_TRUE(c.arm);
  EXPECT_FALSE(c.rotate_mode);
  EXPECT_EQ(c.command.speed_mps, 0.0);  // no driving in a catching room
  EXPECT_LT((vec(c.arm_target_m) - home_base).norm(), 1e-3);
}

TEST(HapticLoopArm, HandleOffsetsAreScaledIntoTheRoomAsSeenFromBehindTheArm) {
  ArmRig r;
  // 1 cm towards the operator, 2 cm to the right, 4 cm down: 2.5 times that
  // away from the launcher (−x), to the arm's right (−y), down.
  const HandleCommand c = r.hold(Eigen::Vector3d(0.02, -0.01, -0.04), 800ms);
  const Eigen::Vector3d expected = home_base + Eigen::Vector3d(-0.025, -0.05, -0.10);
  ASSERT_TRUE(VirtualWalls(r.params.arm->walls).inside(expected));
  EXPECT_LT((vec(c.arm_target_m) - expected).norm(), 1e-3) << vec(c.arm_target_m).transpose();
  EXPECT_LT(r.loop->last().environment_n.norm(), 1e-9);  // inside the walls: nothing pushes
}

TEST(HapticLoopArm, BeyondTheOuterSphereTheTargetStaysInsideAndTheHandleIsPushedBack) {
  ArmRig r;
  // 10 cm up on the handle: the can's base 25 cm higher, 0.79 m from joint 2 (the sphere is 0.63 m).
  const HandleCommand c = r.hold(Eigen::Vector3d(0.0, 0.0, 0.10), 800ms);
  const VirtualWalls walls(r.params.arm->walls);
  EXPECT_TRUE(walls.inside(vec(c.arm_target_m), 1e-9));
  const Eigen::Vector3d joint2 = r.params.arm->walls.joint2_m;
  EXPECT_NEAR((vec(c.arm_target_m) - joint2).norm(), 0.63, 1e-6);
  // The handle sits between the device and the wall; the wall's push on it is
  // downward and towards joint 2, as stiff as the walls' spring on the handle.
  const auto& last = r.loop->last();
  EXPECT_LT(last.environment_n.z(), -1.0);
  const Eigen::Vector3d target = r.params.arm->home_base_m + 2.5 * (r.params.arm->room_from_device * last.handle_position_m);
  const double depth_m = (target - joint2).norm() - 0.63;
  EXPECT_GT(depth_m, 0.0);
  EXPECT_NEAR(last.environment_n.norm(), r.params.arm->walls.stiffness_n_per_m * depth_m / 2.5,
              0.05 * last.environment_n.norm());
}

// How much of the automatic catcher's window an operator can command: the
// thesis's walls (63 cm around joint 2, nothing below it) leave out the
// window's upper corners, whatever the window's distance (its bottom edge is
// at joint 2's height, so a top corner is at least √(0.3² + 0.6²) = 0.67 m
// from it).
TEST(HapticLoopArm, TheWallsCoverMostOfTheCatchingWindowButNotItsUpperCorners) {
  ArmRig r;
  const VirtualWalls walls(r.params.arm->walls);
  const models::ArmPlacement arm = catching_arm();
  const models::CatchWindow w = models::rim_window(*arm.arm);
  int inside = 0, total = 0;
  for (int i = 0; i <= 60; ++i) {
    for (int j = 0; j <= 60; ++j) {
      const Eigen::Vector3d rim_base(w.plane_x_m, w.centre_y_m - w.half_width_m + 0.01 * i,
                                     w.centre_z_m - w.half_height_m + 0.01 * j);
      // The can facing the launcher: its base the can's depth behind the opening.
      const Eigen::Vector3d base = arm.room_T_base * (rim_base - arm.arm->can_depth_m * Eigen::Vector3d::UnitX());
      inside += walls.inside(base, 1e-9) ? 1 : 0;
      ++total;
    }
  }
  const double share = static_cast<double>(inside) / total;
  std::printf("[ figures ] catching window inside the virtual walls (can facing +x): %.1f %%\n", 100.0 * share);
  EXPECT_GT(share, 0.55);
  EXPECT_LT(share, 0.80);
  const Eigen::Vector3d top_corner = arm.room_T_base * Eigen::Vector3d(w.plane_x_m - arm.arm->can_depth_m,
                                                                       w.centre_y_m + w.half_width_m,
                                                                       w.centre_z_m + w.half_height_m);
  EXPECT_FALSE(walls.inside(top_corner));
}

TEST(HapticLoopArm, ADrivingRoomKeepsTheDrivingHandle) {
  server::ServerConfig config;
  EXPECT_FALSE(server::haptic_loop_params(config).arm.has_value());
}

}  // namespace
}  // namespace leadtime::haptics
