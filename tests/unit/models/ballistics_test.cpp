#include "shared/models/ballistics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>

namespace leadtime::models {
namespace {

const BallState throw_state{Eigen::Vector3d(4.7, 0.0, 1.15), Eigen::Vector3d(-5.5, -0.2, 4.3)};

TEST(Ballistics, WithoutDragTheFlightIsTheParabola) {
  BallisticsParams params;
  params.drag_per_m = 0.0;
  for (const double t : {0.1, 0.5, 1.0}) {
    const BallState s = propagate(params, throw_state, t);
    const Eigen::Vector3d expected =
        throw_state.position_m + throw_state.velocity_mps * t + 0.5 * params.gravity_mps2 * t * t;
    EXPECT_LT((s.position_m - expected).norm(), 1e-12) << "t = " << t;
    EXPECT_LT((s.velocity_mps - (throw_state.velocity_mps + params.gravity_mps2 * t)).norm(), 1e-12);
  }
}

// Against the same model at 1/50 of the step: a 1 s flight at 7 m/s with
// drag stays within a micrometre (the issue asks for a millimetre).
TEST(Ballistics, FiveMillisecondStepsMatchAFineReferenceOverOneSecond) {
  const BallisticsParams params;
  const BallState coarse = propagate(params, throw_state, 1.0);
  const BallState fine = propagate(params, throw_state, 1.0, 0.0001);
  const double error = (coarse.position_m - fine.position_m).norm();
  std::cout << "[ figures ] ballistics: 1 s flight, 5 ms RK4 steps vs 0.1 ms: " << error * 1e9 << " nm\n";
  EXPECT_LT(error, 1e-6);
  // Drag matters at these speeds: the drag-free flight lands tens of cm away.
  BallisticsParams no_drag = params;
  no_drag.drag_per_m = 0.0;
  EXPECT_GT((propagate(no_drag, throw_state, 1.0).position_m - fine.position_m).norm(), 0.1);
}

TEST(Ballistics, DragSlowsTheBallAlongItsVelocityAtTheSquaredSpeed) {
  const BallisticsParams params;
  const Eigen::Vector3d v(10.0, 0.0, 0.0);
  const Eigen::Vector3d a = ball_acceleration(params, v);
  EXPECT_NEAR(a.x(), -params.drag_per_m * 100.0, 1e-12);
  EXPECT_NEAR(a.z(), -9.81, 1e-12);
  EXPECT_EQ(ball_acceleration(params, Eigen::Vector3d::Zero()), params.gravity_mps2);
}

// The Jacobian against central differences of the acceleration.
TEST(Ballistics, DragJacobianMatchesFiniteDifferences) {
  const BallisticsParams params;
  const Eigen::Vector3d v(-5.5, -0.2, 4.3);
  const Eigen::Matrix3d j = drag_jacobian(params, v);
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d dv = 1e-6 * Eigen::Vector3d::Unit(k);
    const Eigen::Vector3d column = (ball_acceleration(params, v + dv) - ball_acceleration(params, v - dv)) / 2e-6;
    EXPECT_LT((j.col(k) - column).norm(), 1e-8) << "column " << k;
  }
  EXPECT_EQ(drag_jacobian(params, Eigen::Vector3d::Zero()), Eigen::Matrix3d::Zero());
}

TEST(Ballistics, BackwardsUndoesForwards) {
  const BallisticsParams params;
  const BallState there = propagate(params, throw_state, 0.8);
  const BallState back = propagate(params, there, -0.8);
  EXPECT_LT((back.position_m - throw_state.position_m).norm(), 1e-9);
  EXPECT_LT((back.velocity_mps - throw_state.velocity_mps).norm(), 1e-9);
  const BallState same = propagate(params, throw_state, std::nan(""));
  EXPECT_EQ(same.position_m, throw_state.position_m);
}

}  // namespace
}  // namespace leadtime::models
