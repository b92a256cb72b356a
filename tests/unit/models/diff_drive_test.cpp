#include "shared/models/diff_drive.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace leadtime::drive {
namespace {

using namespace std::chrono_literals;
constexpr std::chrono::duration<double> dt = 5ms;

State drive_for(const Params& p, State s, const Command& c, std::chrono::duration<double> duration) {
  const int steps = static_cast<int>(std::lround(duration / dt));
  for (int i = 0; i < steps; ++i) s = step(p, s, c, dt);
  return s;
}

TEST(DiffDrive, OneMetrePerSecondForTwoSecondsThenStopCoversTwoMetres) {
  const Params p;
  State s = drive_for(p, {}, {1.0, 0.0}, 2s);
  s = drive_for(p, s, {0.0, 0.0}, 2s);
  // Equal acceleration and braking limits: the ramp lost at the start is
  // regained while braking.
  EXPECT_NEAR(s.x_m, 2.0, 0.01);
  EXPECT_NEAR(s.y_m, 0.0, 1e-9);
  EXPECT_NEAR(s.speed_mps, 0.0, 1e-12);
}

TEST(DiffDrive, AccelerationLimitShapesTheSpeedRamp) {
  const Params p;  // 1 m/s² limit
  State s = drive_for(p, {}, {1.5, 0.0}, 0.5s);
  EXPECT_NEAR(s.speed_mps, 0.5, 1e-9);
  EXPECT_NEAR(s.x_m, 0.5 * 1.0 * 0.25, 1e-6);  // ½at²
  s = drive_for(p, s, {1.5, 0.0}, 2s);
  EXPECT_NEAR(s.speed_mps, 1.5, 1e-9);
}

TEST(DiffDrive, BrakingUsesTheBrakingDecelerationAndStopsInVSquaredOverTwoA) {
  Params p;
  p.brake_decel_mps2 = 2.0;
  State s;
  s.speed_mps = 1.2;
  const double x0 = s.x_m;
  s = drive_for(p, s, {0.0, 0.0}, 2s);
  EXPECT_NEAR(s.x_m - x0, 1.2 * 1.2 / (2.0 * 2.0), 1e-3);
  EXPECT_EQ(s.speed_mps, 0.0);
}

TEST(DiffDrive, SpeedIsClampedToTheLimitBothWays) {
  const Params p;
  EXPECT_NEAR(drive_for(p, {}, {9.0, 0.0}, 5s).speed_mps, p.max_speed_mps, 1e-9);
  EXPECT_NEAR(drive_for(p, {}, {-9.0, 0.0}, 5s).speed_mps, -p.max_speed_mps, 1e-9);
}

TEST(DiffDrive, ConstantCurvatureTracesACircleOfRadiusOneOverKappa) {
  const Params p;
  const double kappa = 0.5;  // radius 2 m, turn rate 0.25 rad/s at 0.5 m/s
  State s;
  s.speed_mps = 0.5;
  s.turn_rate_radps = 0.25;
  const double full_turn_s = 2.0 * std::numbers::pi / 0.25;
  s = drive_for(p, s, {0.5, kappa}, std::chrono::duration<double>(full_turn_s / 2.0));
  // Half a left turn from the origin heading +x ends 2r to the left.
  EXPECT_NEAR(s.x_m, 0.0, 5e-3);
  EXPECT_NEAR(s.y_m, 4.0, 5e-3);
  EXPECT_NEAR(std::abs(s.heading_rad), std::numbers::pi, 5e-3);
}

TEST(DiffDrive, SpeedingUpAndBrakingKeepToTheCommandedArc) {
  const Params p;
  State s;
  const Command c{1.5, 0.8};  // ω = 1.2 rad/s at full speed, within every limit
  for (int i = 1; i <= 400; ++i) {
    s = step(p, s, c, dt);
    if (s.speed_mps > 0.05) {
      ASSERT_NEAR(s.turn_rate_radps / s.speed_mps, 0.8, 0.05) << "step " << i;
    }
  }
  // Braking with the same curvature: the path curvature stays put.
  for (int i = 1; i <= 400 && s.speed_mps > 0.05; ++i) {
    s = step(p, s, {0.0, 0.8}, dt);
    if (s.speed_mps > 0.05) {
      ASSERT_NEAR(s.turn_rate_radps / s.speed_mps, 0.8, 0.05) << "braking step " << i;
    }
  }
}

TEST(DiffDrive, TurnRateLimitKeepsThePathCurvature) {
  const Params p;  // 2.5 rad/s limit
  const Target t = target_of(p, {1.0, 5.0});
  EXPECT_NEAR(t.turn_rate_radps, 2.5, 1e-12);
  EXPECT_NEAR(t.speed_mps, 0.5, 1e-12);
  EXPECT_NEAR(t.turn_rate_radps / t.speed_mps, 5.0, 1e-12);
  const Target back = target_of(p, {-1.0, 5.0});
  EXPECT_NEAR(back.speed_mps, -0.5, 1e-12);
  EXPECT_NEAR(back.turn_rate_radps, -2.5, 1e-12);
}

TEST(DiffDrive, StepSizeHardlyMattersSoServerAndAgentAgree) {
  // The agent steps at its control rate, the server's predictor at another.
  const Params p;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> v(-1.5, 1.5), k(-2.0, 2.0);
  State fine, coarse;
  for (int segment = 0; segment < 20; ++segment) {
    const Command c{v(rng), k(rng)};
    for (int i = 0; i < 50; ++i) fine = step(p, fine, c, 1ms);
    for (int i = 0; i < 5; ++i) coarse = step(p, coarse, c, 10ms);
  }
  EXPECT_NEAR(fine.x_m, coarse.x_m, 0.02);
  EXPECT_NEAR(fine.y_m, coarse.y_m, 0.02);
  EXPECT_NEAR(wrap_angle(fine.heading_rad - coarse.heading_rad), 0.0, 0.02);
}

TEST(DiffDrive, ZeroOrNegativeStepChangesNothing) {
  const State s{1.0, 2.0, 0.3, 0.4, 0.1};
  const State same = step(Params{}, s, {1.0, 1.0}, 0s);
  EXPECT_EQ(same.x_m, s.x_m);
  EXPECT_EQ(same.speed_mps, s.speed_mps);
}

TEST(DiffDrive, WrapAngleStaysInHalfOpenInterval) {
  EXPECT_NEAR(wrap_angle(3.0 * std::numbers::pi), std::numbers::pi, 1e-12);
  EXPECT_NEAR(wrap_angle(-std::numbers::pi), std::numbers::pi, 1e-12);
  EXPECT_NEAR(wrap_angle(0.5), 0.5, 1e-15);
  EXPECT_NEAR(wrap_angle(-7.0), -7.0 + 2.0 * std::numbers::pi, 1e-12);
}

}  // namespace
}  // namespace leadtime::drive
