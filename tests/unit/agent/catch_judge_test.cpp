#include "robot_agent/catching/catch_judge.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace leadtime::agent {
namespace {

// The can of the puma-like arm: 4.5 cm inner radius; a 3.5 cm ball.
constexpr double can_r = 0.045;
constexpr double ball_r = 0.035;
const CanPose can{Eigen::Vector3d(0.57, -0.10, 1.40), Eigen::Vector3d::UnitX()};

// A straight run towards −x at height z and side y, 1 mm steps.
ThrowOutcome run(CatchJudge& judge, double y, double z, double from_x = 1.0, double to_x = 0.3) {
  judge.start();
  Eigen::Vector3d p(from_x, y, z);
  while (p.x() > to_x) {
    const Eigen::Vector3d next = p - Eigen::Vector3d(0.001, 0, 0);
    if (judge.observe(p, next, can) != ThrowOutcome::in_flight) break;
    p = next;
  }
  judge.end_missed();
  return judge.outcome();
}

TEST(CatchJudge, ThroughTheOpeningWithinTheClearanceIsACatch) {
  CatchJudge judge(can_r, ball_r);
  EXPECT_EQ(run(judge, -0.10, 1.40), ThrowOutcome::caught);
  EXPECT_NEAR(judge.closest_m(), 0.0, 1e-9);
  EXPECT_EQ(run(judge, -0.10 + 0.0099, 1.40), ThrowOutcome::caught);  // 1 cm clearance
  EXPECT_EQ(run(judge, -0.10, 1.40 - 0.0099), ThrowOutcome::caught);
}

TEST(CatchJudge, HittingTheRimOrPassingBesideIsAMissWithTheClosestDistance) {
  CatchJudge judge(can_r, ball_r);
  EXPECT_EQ(run(judge, -0.10 + 0.0101, 1.40), ThrowOutcome::missed);
  EXPECT_NEAR(judge.closest_m(), 0.0101, 1e-9);
  EXPECT_EQ(run(judge, 0.05, 1.45), ThrowOutcome::missed);
  EXPECT_NEAR(judge.closest_m(), std::hypot(0.15, 0.05), 1e-9);
}

// From behind (out of the can's bottom) is no catch, nor is a ball that
// stops short of the opening.
TEST(CatchJudge, OnlyInwardsThroughTheOpeningCounts) {
  CatchJudge judge(can_r, ball_r);
  judge.start();
  Eigen::Vector3d p(0.3, -0.10, 1.40);
  for (int i = 0; i < 600; ++i) {
    const Eigen::Vector3d next = p + Eigen::Vector3d(0.001, 0, 0);
    (void)judge.observe(p, next, can);
    p = next;
  }
  EXPECT_EQ(judge.outcome(), ThrowOutcome::in_flight);
  judge.end_missed();
  EXPECT_EQ(judge.outcome(), ThrowOutcome::missed);
  EXPECT_EQ(run(judge, -0.10, 1.40, 1.0, 0.6), ThrowOutcome::missed);
  EXPECT_NEAR(judge.closest_m(), 0.03, 0.0011);
}

TEST(CatchJudge, NonFiniteStepsAreIgnoredAndAFinishedThrowStaysFinished) {
  CatchJudge judge(can_r, ball_r);
  judge.start();
  const Eigen::Vector3d nan(std::nan(""), 0, 0);
  EXPECT_EQ(judge.observe(nan, Eigen::Vector3d(0.5, -0.1, 1.4), can), ThrowOutcome::in_flight);
  EXPECT_TRUE(std::isinf(judge.closest_m()));
  EXPECT_EQ(run(judge, -0.10, 1.40), ThrowOutcome::caught);
  judge.end_missed();
  EXPECT_EQ(judge.outcome(), ThrowOutcome::caught);
}

}  // namespace
}  // namespace leadtime::agent
