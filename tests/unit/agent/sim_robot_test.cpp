#include "robot_agent/sim_robot.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "shared/core/error.hpp"
#include "shared/world/world_map.hpp"

namespace leadtime::agent {
namespace {

using namespace std::chrono_literals;

// A room 6 m long: the wall ahead of the start is at x = 5; a 2 cm thin wall stands off to the side at y = 2.
std::shared_ptr<const world::CollisionWorld> corridor(double radius_m) {
  return std::make_shared<const world::CollisionWorld>(
      world::parse_world_map("leadtime-map 1\nroom r -1 -3 5 -3 5 5 -1 5\nrect thin 2 3 4 0.02 0\n", "corridor.map"),
      radius_m);
}

SimRobotParams perfect(std::shared_ptr<const world::CollisionWorld> w) {
  SimRobotParams p;
  p.backlash_m = p.odometry_noise = p.odometry_scale_error = p.odometry_heading_drift_radps = 0.0;
  p.world = std::move(w);
  return p;
}

// Runs `robot` under `command` for `seconds` in 5 ms steps; returns the largest x it reached.
double drive(SimRobot& robot, drive::Command command, double seconds) {
  double max_x = robot.truth().x_m;
  for (int i = 0; i < static_cast<int>(seconds / 0.005); ++i) {
    robot.step(command, 5ms);
    max_x = std::max(max_x, robot.truth().x_m);
  }
  return max_x;
}

TEST(SimRobotCollisions, DrivenAtAWallItStopsOneRadiusShortAndCountsOne) {
  SimRobot robot(perfect(corridor(0.25)));
  const double max_x = drive(robot, {1.0, 0.0}, 8.0);
  EXPECT_NEAR(robot.truth().x_m, 5.0 - 0.25, 1e-9);
  EXPECT_LE(max_x, 5.0 - 0.25 + 1e-9);  // never through, not even for a step
  EXPECT_NEAR(robot.truth().y_m, 0.0, 1e-12);
  EXPECT_EQ(robot.truth().speed_mps, 0.0);
  EXPECT_EQ(robot.truth().turn_rate_radps, 0.0);
  EXPECT_EQ(robot.collisions(), 1u);
  EXPECT_TRUE(robot.in_contact());
  EXPECT_NEAR(robot.last_contact().x_m, 4.75, 1e-9);
  // Pushing on against the wall is the same contact, not new ones.
  (void)drive(robot, {1.0, 0.0}, 2.0);
  EXPECT_EQ(robot.collisions(), 1u);
  EXPECT_NEAR(robot.truth().x_m, 4.75, 1e-9);
  // The odometry counted only the travel the wheels made.
  EXPECT_NEAR(robot.odometry().x_m, 4.75, 1e-9);
}

TEST(SimRobotCollisions, DrivingAwayAndBackCountsTwo) {
  SimRobot robot(perfect(corridor(0.25)));
  (void)drive(robot, {1.0, 0.0}, 8.0);
  ASSERT_EQ(robot.collisions(), 1u);
  (void)drive(robot, {-0.5, 0.0}, 2.0);
  EXPECT_FALSE(robot.in_contact());
  EXPECT_LT(robot.truth().x_m, 4.0);
  EXPECT_EQ(robot.collisions(), 1u);
  (void)drive(robot, {0.5, 0.0}, 6.0);
  EXPECT_EQ(robot.collisions(), 2u);
  EXPECT_NEAR(robot.truth().x_m, 4.75, 1e-9);
}

TEST(SimRobotCollisions, BackingOffLessThanTheReleaseDistanceIsStillTheSameContact) {
  SimRobot robot(perfect(corridor(0.25)));
  (void)drive(robot, {1.0, 0.0}, 8.0);
  // A tap backwards: a tenth of a millimetre, well under the 5 mm release distance.
  robot.step({-1.0, 0.0}, 5ms);
  robot.step({-1.0, 0.0}, 5ms);
  robot.step({0.0, 0.0}, 5ms);
  EXPECT_GT(5.0 - 0.25 - robot.truth().x_m, 0.0);
  EXPECT_LT(5.0 - 0.25 - robot.truth().x_m, SimRobot::contact_release_m);
  (void)drive(robot, {1.0, 0.0}, 1.0);
  EXPECT_EQ(robot.collisions(), 1u);
}

TEST(SimRobotCollisions, AThinWallStopsItAtFullSpeedWithBacklashAndNoise) {
  SimRobotParams p;  // the default, imperfect robot
  p.world = corridor(0.25);
  SimRobot robot(p);
  // Turn towards +y, then straight at the 2 cm wall (y 2.99..3.01) at 1.5 m/s: 7.5 mm per step.
  double max_y = 0.0;
  for (int i = 0; i < 2000; ++i) {
    const drive::Command c = i < 300 ? drive::Command{0.5, 2.0} : drive::Command{1.5, 0.0};
    robot.step(c, 5ms);
    max_y = std::max(max_y, robot.truth().y_m);
  }
  EXPECT_EQ(robot.collisions(), 1u);
  EXPECT_LT(max_y, 2.99 - 0.25 + 1e-9);
  EXPECT_NEAR(world::clearance_m(*p.world, robot.truth().x_m, robot.truth().y_m), 0.0, 1e-9);
  EXPECT_EQ(world::nearest_thing(*p.world, robot.truth().x_m, robot.truth().y_m), "thin");
}

TEST(SimRobotCollisions, ACurvedApproachStopsTouchingTheWall) {
  SimRobot robot(perfect(corridor(0.1)));
  (void)drive(robot, {1.0, -0.2}, 10.0);  // a gentle right turn into the wall at y = −3 or x = 5
  EXPECT_EQ(robot.collisions(), 1u);
  const auto w = corridor(0.1);
  EXPECT_NEAR(world::clearance_m(*w, robot.truth().x_m, robot.truth().y_m), 0.0, 1e-9);
}

TEST(SimRobotCollisions, WithoutAWorldNothingIsEverHit) {
  SimRobot robot(perfect(nullptr));
  (void)drive(robot, {1.0, 0.0}, 8.0);
  EXPECT_EQ(robot.collisions(), 0u);
  EXPECT_GT(robot.truth().x_m, 7.0);
}

TEST(SimRobotCollisions, AStartInsideSomethingIsRefused) {
  const auto w = std::make_shared<const world::CollisionWorld>(
      world::parse_world_map("leadtime-map 1\nroom r -5 -5 5 -5 5 5 -5 5\ncircle pillar 0.3 0 0.1\n", "p.map"), 0.25);
  try {
    SimRobot robot(perfect(w));
    FAIL() << "started inside the pillar";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("inside 'pillar'"), std::string::npos) << e.what();
  }
}

TEST(SimRobotAsARobot, ReportsALocalizationEvery200msEach150msAfterItWasMeasured) {
  SimRobotParams p = perfect(corridor(0.25));
  p.laser_noise_m = p.laser_heading_noise_rad = 0.0;
  SimRobot robot(p);
  robot.start_at(1s);
  RobotCommand forward;
  forward.drive.command = {1.0, 0.0};
  std::vector<std::pair<std::chrono::nanoseconds, LocalizationFix>> reported;
  for (std::chrono::nanoseconds t = 1s; t < 2s; t += robot.cycle()) {
    robot.write(t, forward);
    RobotState state;
    robot.read(t, state);
    for (std::size_t i = 0; i < state.drive.localization_count; ++i) {
      reported.emplace_back(t, state.drive.localizations[i]);
    }
    EXPECT_DOUBLE_EQ(state.drive.truth->x_m, robot.truth().x_m);
    robot.run_cycle(t);
  }
  ASSERT_EQ(reported.size(), 5u);  // measured at 1.0, 1.2, … 1.8 s; the last ready at 1.95 s
  for (std::size_t i = 0; i < reported.size(); ++i) {
    const auto measured = 1s + 200ms * static_cast<int>(i);
    EXPECT_EQ(reported[i].second.measured_at, measured);
    EXPECT_EQ(reported[i].first, measured + 150ms);
  }
  EXPECT_EQ(reported[0].second.pose.x_m, 0.0);  // where it stood when measured, not when reported
  EXPECT_GT(reported[1].second.pose.x_m, 0.0);
  EXPECT_NEAR(robot.truth().x_m, 0.5 * 1.0 * 1.0, 0.01);  // 1 s at 1 m/s², from rest
}

TEST(SimRobotAsARobot, ABumpSaysWhatItRanInto) {
  SimRobot robot(perfect(corridor(0.25)));
  (void)drive(robot, {1.0, 0.0}, 8.0);
  EXPECT_EQ(robot.last_contact_with(), "r");
  RobotState state;
  robot.read(0s, state);
  EXPECT_EQ(state.drive.collisions, 1u);
  EXPECT_EQ(state.drive.last_contact_with, "r");
  EXPECT_NEAR(state.drive.last_contact.x_m, 4.75, 1e-9);
}

TEST(SimRobotAsARobot, APeriodThatIsNotPositiveIsRefusedByName) {
  const auto refused = [](void (*spoil)(SimRobotParams&)) -> std::string {
    SimRobotParams p;
    spoil(p);
    try {
      const SimRobot robot(p);
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_EQ(refused([](SimRobotParams& p) { p.control_period = std::chrono::nanoseconds{0}; }),
            "simulated robot: control_period must be positive");
  EXPECT_EQ(refused([](SimRobotParams& p) { p.localization_period = -1ms; }),
            "simulated robot: localization_period must be positive");
  EXPECT_EQ(refused([](SimRobotParams&) {}), "");
}

}  // namespace
}  // namespace leadtime::agent
