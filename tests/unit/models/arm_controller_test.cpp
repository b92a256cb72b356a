#include "shared/models/arm_controller.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <numbers>
#include <string>

#include "shared/core/error.hpp"
#include "shared/models/ballistics.hpp"
#include "tests/support/catching_arm.hpp"

namespace leadtime::models {
namespace {

using namespace std::chrono_literals;

using testing::catching_room_mount;

ArmController controller(const world::ArmMount& mount = catching_room_mount()) {
  return ArmController(place_arm(mount), ArmControllerParams{});
}

void run(ArmController& c, std::chrono::duration<double> for_s) {
  for (auto t = 0.0s; t < for_s; t += 1ms) c.step(1ms);
}

// A ball estimate known exactly, `before_s` ahead of its crossing of the
// plane x = `plane_x` at `through` (room frame), flying at about 7 m/s.
BallEstimate exact_throw(const Eigen::Vector3d& through, double before_s) {
  BallisticsParams ballistics;
  BallState at;
  at.position_m = through;
  at.velocity_mps = Eigen::Vector3d(-6.5, 0.4, -2.0);
  BallEstimate e;
  e.state = propagate(ballistics, at, -before_s);
  e.covariance = BallCovariance::Identity() * 1e-6;
  e.valid = true;
  e.time = 0ns;
  return e;
}

TEST(ArmController, HomeRimFacesTheLauncherAtTheWindowCentre) {
  const ArmPlacement p = place_arm(catching_room_mount());
  const CanPose can = can_pose(p, p.arm->home_rad);
  // The can's base at (0.45, -0.10, 0.65) above the base, the rim 0.12 m on along +x.
  EXPECT_NEAR(can.rim_centre_m.x(), 0.57, 1e-9);
  EXPECT_NEAR(can.rim_centre_m.y(), -0.10, 1e-9);
  EXPECT_NEAR(can.rim_centre_m.z(), 1.40, 1e-9);
  EXPECT_NEAR(can.axis.x(), 1.0, 1e-9);
  const CatchWindow w = rim_window(*p.arm);
  EXPECT_NEAR(w.plane_x_m, 0.57, 1e-9);
  EXPECT_NEAR(w.centre_y_m, -0.10, 1e-9);
  EXPECT_NEAR(w.centre_z_m, 0.60, 1e-9);
}

TEST(ArmController, AnUnknownModelIsRefusedByName) {
  world::ArmMount m = catching_room_mount();
  m.model = "scara";
  try {
    (void)place_arm(m);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'scara'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("puma-like"), std::string::npos) << e.what();
  }
}

TEST(ArmController, TargetControlTakesTheCanBaseThereAndStops) {
  ArmController c = controller();
  const Eigen::Vector3d target(0.40, 0.15, 1.55);
  c.command(ArmControl::target, target);
  run(c, 1s);
  const ArmPlacement& p = c.placement();
  const Eigen::Vector3d base = (p.room_T_base * forward_kinematics(*p.arm, c.state().q_rad)[arm_joints]).translation();
  EXPECT_LT((base - target).norm(), 1e-6);
  EXPECT_LT(c.state().qd_radps.norm(), 1e-9);
  EXPECT_FALSE(c.assisted());
  EXPECT_EQ(c.counters().goals, 1u);
}

TEST(ArmController, ASteeredCanFacesTheMapsApproachElevationOverTheWholeWindow) {
  world::ArmMount mount = catching_room_mount();
  mount.approach_elevation_deg = 30.0;
  const ArmPlacement p = place_arm(mount);
  EXPECT_NEAR(p.target_approach.x(), std::cos(std::numbers::pi / 6), 1e-12);
  EXPECT_NEAR(p.target_approach.z(), 0.5, 1e-12);
  // The window's centre and corners, as the can's rim (base = rim − depth · approach).
  const CatchWindow w = rim_window(*p.arm);
  // (The upper corner on −y is beyond the forearm at any elevation with the can facing +x: only
  // a can turned towards +y reaches it, as automatic control turns it for a ball going there.)
  for (const auto& [dy, dz] : {std::pair{0.0, 0.0}, {-1.0, -1.0}, {1.0, -1.0}, {1.0, 1.0}}) {
    ArmController c(p, ArmControllerParams{});
    const Eigen::Vector3d rim(w.plane_x_m, w.centre_y_m + dy * w.half_width_m, w.centre_z_m + dz * w.half_height_m);
    const Eigen::Vector3d room_rim = p.room_T_base * rim;
    c.command(ArmControl::target, room_rim - p.arm->can_depth_m * (p.room_T_base.linear() * p.target_approach));
    run(c, 1s);
    EXPECT_EQ(c.counters().refused_targets, 0u) << dy << " " << dz;
    EXPECT_LT((c.can().rim_centre_m - room_rim).norm(), 1e-6) << dy << " " << dz;
    // Tilted as asked, or less where the arm cannot (its far upper corner), never down.
    const double elevation_deg = std::asin(c.can().axis.z()) * 180.0 / std::numbers::pi;
    EXPECT_LE(elevation_deg, 30.0 + 1e-6) << dy << " " << dz;
    EXPECT_GE(elevation_deg, -1e-6) << dy << " " << dz;
    if (dy == 0.0) {
      EXPECT_NEAR(elevation_deg, 30.0, 1e-6);
    }
  }
}

TEST(ArmController, AnUnreachableOrNonFiniteTargetKeepsTheGoalAndIsCounted) {
  ArmController c = controller();
  const JointVector before = c.goal_rad();
  c.command(ArmControl::target, Eigen::Vector3d(2.5, 0.0, 1.0));
  c.command(ArmControl::target, Eigen::Vector3d(std::nan(""), 0.0, 1.0));
  EXPECT_EQ(c.counters().refused_targets, 2u);
  EXPECT_EQ((c.goal_rad() - before).norm(), 0.0);
}

TEST(ArmController, AutomaticControlMeetsTheBallWithTheCanFacingIt) {
  ArmController c = controller();
  c.command(ArmControl::automatic, Eigen::Vector3d::Zero());
  const Eigen::Vector3d through(0.57, 0.12, 1.55);
  const BallEstimate e = exact_throw(through, 0.6);
  c.on_ball_estimate(e);
  ASSERT_TRUE(c.assisted());
  ASSERT_TRUE(c.catch_point().has_value());
  EXPECT_NEAR(c.catch_point()->time_to_go_s, 0.6, 0.005);
  run(c, 0.6s);
  const CanPose can = c.can();
  EXPECT_LT((can.rim_centre_m - through).norm(), 0.005) << can.rim_centre_m.transpose();
  const BallState there = propagate(BallisticsParams{}, e.state, 0.6);
  EXPECT_LT(can.axis.dot(there.velocity_mps.normalized()), -0.999);
  // Over: back home.
  c.clear_catch();
  EXPECT_FALSE(c.assisted());
  EXPECT_EQ((c.goal_rad() - c.placement().arm->home_rad).norm(), 0.0);
}

// After the watchdog's stop an automatic command sends the arm home (it would
// hold where it braked, for ever, with no ball); without a stop, or once
// another command came in between, automatic control keeps the goal it has
// until the first ball estimate: system C takes over from the operator's target.
TEST(ArmController, AutomaticControlAfterAStopGoesHomeOtherwiseKeepsItsGoal) {
  const Eigen::Vector3d target(0.40, 0.15, 1.55);
  const auto stopped_on_the_way = [&] {
    ArmController c = controller();
    c.command(ArmControl::target, target);
    run(c, 0.1s);
    c.stop();
    run(c, 1s);
    return c;
  };
  ArmController a = stopped_on_the_way();
  const JointVector braked = a.state().q_rad;
  ASSERT_GT((braked - a.placement().arm->home_rad).norm(), 0.1) << "the stop left the arm at home: nothing to test";
  EXPECT_EQ((a.goal_rad() - braked).norm(), 0.0);
  a.command(ArmControl::automatic, Eigen::Vector3d::Zero());
  EXPECT_EQ((a.goal_rad() - a.placement().arm->home_rad).norm(), 0.0);
  // Stopped, then a target, then automatic: the takeover keeps the target's goal.
  ArmController b = stopped_on_the_way();
  b.command(ArmControl::target, target);
  const JointVector aimed = b.goal_rad();
  b.command(ArmControl::automatic, Eigen::Vector3d::Zero());
  EXPECT_EQ((b.goal_rad() - aimed).norm(), 0.0);
  // Never stopped: the same.
  ArmController c = controller();
  c.command(ArmControl::target, target);
  const JointVector aimed_from_home = c.goal_rad();
  c.command(ArmControl::automatic, Eigen::Vector3d::Zero());
  EXPECT_EQ((c.goal_rad() - aimed_from_home).norm(), 0.0);
  // And a second automatic command after the stop's keeps home.
  a.command(ArmControl::automatic, Eigen::Vector3d::Zero());
  EXPECT_EQ((a.goal_rad() - a.placement().arm->home_rad).norm(), 0.0);
}

TEST(ArmController, AnUncertainEstimateDoesNotMoveTheArm) {
  ArmController c = controller();
  c.command(ArmControl::automatic, Eigen::Vector3d::Zero());
  BallEstimate e = exact_throw(Eigen::Vector3d(0.57, 0.12, 1.55), 0.6);
  e.covariance.bottomRightCorner<3, 3>() *= 1e6;  // velocity σ 1 m/s: half a metre at the window
  c.on_ball_estimate(e);
  EXPECT_FALSE(c.assisted());
  EXPECT_EQ(c.counters().uncertain_estimates, 1u);
  EXPECT_EQ(c.counters().goals, 0u);
}

TEST(ArmController, ARotatedAndMovedArmCatchesInItsOwnFrame) {
  world::ArmMount m = catching_room_mount();
  m.pose.x_m = 1.0;
  m.pose.y_m = -2.0;
  m.pose.heading_rad = std::numbers::pi / 2;  // facing +y
  ArmController c = controller(m);
  const CanPose home = c.can();
  EXPECT_NEAR(home.rim_centre_m.x(), 1.10, 1e-9);
  EXPECT_NEAR(home.rim_centre_m.y(), -1.43, 1e-9);
  EXPECT_NEAR(home.axis.y(), 1.0, 1e-9);
  c.command(ArmControl::automatic, Eigen::Vector3d::Zero());
  // A ball flying along -y into the window 5 cm off its centre.
  BallisticsParams ballistics;
  BallState at;
  at.position_m = Eigen::Vector3d(1.15, -1.43, 1.30);
  at.velocity_mps = Eigen::Vector3d(0.2, -6.5, -2.0);
  BallEstimate e;
  e.state = propagate(ballistics, at, -0.5);
  e.covariance = BallCovariance::Identity() * 1e-6;
  e.valid = true;
  c.on_ball_estimate(e);
  ASSERT_TRUE(c.assisted());
  run(c, 0.5s);
  EXPECT_LT((c.can().rim_centre_m - at.position_m).norm(), 0.005) << c.can().rim_centre_m.transpose();
}

}  // namespace
}  // namespace leadtime::models
