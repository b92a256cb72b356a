#include "server/haptics/force_laws.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace leadtime::haptics {
namespace {

constexpr double tol = 1e-12;

struct Laws : ::testing::Test {
  DrivingForceParams p;
  HandleMapping m;
  drive::Params limits;
};

TEST_F(Laws, HandleAtThePredictedStateFeelsOnlyTheZeroPull) {
  const FeltState felt{1.0, 0.5, 0.5};
  const Eigen::Vector2d at = rest_point(p, m, felt, false);
  // eq. 3.1: x = −kκ κ, y = kv v
  EXPECT_NEAR(at.x(), -m.curvature_scale_m_per_inv_m * 0.5, tol);
  EXPECT_NEAR(at.y(), m.speed_scale_m_per_mps * 1.0, tol);
  const DrivingForces f = driving_forces(p, m, at, Eigen::Vector2d::Zero(), felt, false);
  EXPECT_NEAR(f.spring.norm(), 0.0, tol);
  EXPECT_NEAR(f.damping.norm(), 0.0, tol);
  EXPECT_NEAR(f.zero_pull.x(), -p.zero_pull_n_per_m * at.x(), tol);
  EXPECT_NEAR(f.zero_pull.y(), -p.zero_pull_n_per_m * at.y(), tol);
}

TEST_F(Laws, SpringPullsTheHandleBackTowardWhatTheRobotWillDo) {
  // The operator asks for 1.5 m/s while the robot will be at 0.5 m/s: pulled back, linearly.
  const FeltState felt{0.5, 0.0, 0.0};
  const Eigen::Vector2d handle = m.to_handle(1.5, 0.0).y_m * Eigen::Vector2d::UnitY();
  const DrivingForces f = driving_forces(p, m, handle, Eigen::Vector2d::Zero(), felt, false);
  EXPECT_NEAR(f.spring.y(), -p.spring_y_n_per_m * m.speed_scale_m_per_mps * 1.0, tol);
  EXPECT_NEAR(f.spring.x(), 0.0, tol);
  // Twice the difference, twice the force.
  const Eigen::Vector2d further = m.to_handle(2.5, 0.0).y_m * Eigen::Vector2d::UnitY();
  const DrivingForces g = driving_forces(p, m, further, Eigen::Vector2d::Zero(), felt, false);
  EXPECT_NEAR(g.spring.y(), 2.0 * f.spring.y(), tol);
}

TEST_F(Laws, SpringSignInCurvatureFollowsEquationThreePointOne) {
  // The robot will turn left (κ > 0), whose handle point is to the operator's left (x < 0):
  // a handle held straight is pulled left.
  const FeltState felt{1.0, 2.0, 2.0};
  const Eigen::Vector2d handle(0.0, m.speed_scale_m_per_mps * 1.0);
  const DrivingForces f = driving_forces(p, m, handle, Eigen::Vector2d::Zero(), felt, false);
  EXPECT_LT(f.spring.x(), 0.0);
  EXPECT_NEAR(f.spring.x(), -p.spring_x_n_per_m * (0.0 - (-m.curvature_scale_m_per_inv_m * 2.0)), tol);
  // And the command of a handle moved left is a left turn.
  const drive::Command c = handle_command(p, m, limits, Eigen::Vector2d(-0.02, 0.05), false);
  EXPECT_NEAR(c.curvature_per_m, 2.0, 1e-12);
  EXPECT_NEAR(c.speed_mps, 1.0, 1e-12);
}

TEST_F(Laws, DampingOpposesHandleVelocity) {
  const DrivingForces f =
      driving_forces(p, m, Eigen::Vector2d::Zero(), Eigen::Vector2d(0.1, -0.2), FeltState{}, false);
  EXPECT_NEAR(f.damping.x(), -p.damping_n_s_per_m * 0.1, tol);
  EXPECT_NEAR(f.damping.y(), p.damping_n_s_per_m * 0.2, tol);
}

TEST_F(Laws, CommandsAreClampedToTheRobotsLimits) {
  const drive::Command c = handle_command(p, m, limits, Eigen::Vector2d(-1.0, 1.0), false);
  EXPECT_EQ(c.speed_mps, limits.max_speed_mps);
  EXPECT_EQ(c.curvature_per_m, limits.max_curvature_per_m);
  EXPECT_EQ(c.mode, drive::Command::Mode::arc);
}

TEST_F(Laws, RotateModeCommandsTurnRateAndHoldsSpeedAtZero) {
  const FeltState felt{0.0, 0.0, 1.0};  // will be turning left at 1 rad/s
  const Eigen::Vector2d rest = rest_point(p, m, felt, true);
  EXPECT_NEAR(rest.x(), -p.turn_rate_scale_m_per_radps * 1.0, tol);
  EXPECT_NEAR(rest.y(), 0.0, tol);
  // A handle pushed forward in rotate mode is pulled back to zero speed.
  const DrivingForces f = driving_forces(p, m, Eigen::Vector2d(rest.x(), 0.03), Eigen::Vector2d::Zero(), felt, true);
  EXPECT_NEAR(f.spring.y(), -p.spring_y_n_per_m * 0.03, tol);
  EXPECT_NEAR(f.spring.x(), 0.0, tol);
  const drive::Command c = handle_command(p, m, limits, Eigen::Vector2d(-0.02, 0.03), true);
  EXPECT_EQ(c.mode, drive::Command::Mode::spin);
  EXPECT_NEAR(c.turn_rate_radps, 0.02 / p.turn_rate_scale_m_per_radps, 1e-12);
  EXPECT_EQ(c.speed_mps, 0.0);
}

TEST(CurvatureFilter, FollowsThePathAtSpeedAndTheCommandAtRest) {
  CurvatureFilter f;
  // 1 m/s turning at 0.5 rad/s is κ = 0.5 /m; after 0.5 m (ten distance constants) it is there.
  for (int i = 0; i < 500; ++i) (void)f.update(1.0, 0.5, 0.5, 0.001);
  EXPECT_NEAR(f.value(), 0.5, 1e-3);
  // At standstill ω/v says nothing; the command moves it, slowly (2 /s).
  f.reset(0.0);
  for (int i = 0; i < 100; ++i) (void)f.update(0.0, 0.0, 1.0, 0.001);
  EXPECT_NEAR(f.value(), 1.0 - std::exp(-2.0 * 0.1), 1e-9);
}

}  // namespace
}  // namespace leadtime::haptics
