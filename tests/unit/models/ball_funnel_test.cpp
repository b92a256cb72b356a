#include "shared/models/ball_funnel.hpp"

#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <cmath>

namespace leadtime::models {
namespace {

BallEstimate flying(double position_sigma_m) {
  BallEstimate e;
  e.valid = true;
  e.time = std::chrono::seconds(10);
  e.state = {Eigen::Vector3d(4.0, 0.0, 1.5), Eigen::Vector3d(-5.5, 0.0, 2.0)};
  e.covariance = BallCovariance::Identity() * 1e-4;
  e.covariance.block<3, 3>(0, 0) = position_sigma_m * position_sigma_m * Eigen::Matrix3d::Identity();
  return e;
}

TEST(BallFunnel, AnIsotropicCovarianceGivesACircleOfTwoSigma) {
  FunnelSample s;
  cross_section(0.03 * 0.03 * Eigen::Matrix3d::Identity(), Eigen::Vector3d(-1, 0, 0.3), 2.0, s);
  EXPECT_NEAR(s.semi_axes_m[0], 0.06, 1e-12);
  EXPECT_NEAR(s.semi_axes_m[1], 0.06, 1e-12);
  EXPECT_NEAR(s.axis_a.dot(s.direction), 0.0, 1e-12);
  EXPECT_NEAR(s.axis_b.dot(s.direction), 0.0, 1e-12);
  EXPECT_NEAR(s.axis_a.dot(s.axis_b), 0.0, 1e-12);
  EXPECT_NEAR(s.direction.norm(), 1.0, 1e-12);
}

// Uncertainty along the flight is not across it; a spread sideways is.
TEST(BallFunnel, TheCrossSectionKeepsOnlyWhatIsAcrossTheFlight) {
  const Eigen::Vector3d d(-1, 0, 0);
  FunnelSample s;
  cross_section(0.1 * 0.1 * d * d.transpose(), d, 2.0, s);
  EXPECT_LT(s.semi_axes_m[0], 1e-9);
  Eigen::Matrix3d p = 0.01 * 0.01 * Eigen::Matrix3d::Identity();
  p(1, 1) = 0.05 * 0.05;  // sideways (y)
  cross_section(p, d, 2.0, s);
  EXPECT_NEAR(s.semi_axes_m[0], 0.10, 1e-12);
  EXPECT_NEAR(s.semi_axes_m[1], 0.02, 1e-12);
  EXPECT_NEAR(std::abs(s.axis_a.y()), 1.0, 1e-12);
}

TEST(BallFunnel, SamplesFollowTheFlightWidenAndStopBehindTheArm) {
  const BallFilterParams filter;
  const FunnelParams params;
  std::array<FunnelSample, 200> out;
  const std::size_t n = project_funnel(filter, params, flying(0.01), out);
  ASSERT_GT(n, 30u);
  ASSERT_LT(n, out.size());
  const BallEstimate e = flying(0.01);
  for (std::size_t i = 0; i < n; ++i) {
    EXPECT_NEAR(out[i].t_s, 0.02 * static_cast<double>(i), 1e-12);
    const BallState truth = propagate(filter.ballistics, e.state, out[i].t_s);
    EXPECT_LT((out[i].centre_m - truth.position_m).norm(), 1e-6) << i;
    if (i > 0) {
      EXPECT_GT(out[i].semi_axes_m[0], out[i - 1].semi_axes_m[0]) << i;
    }
  }
  EXPECT_NEAR(out[0].semi_axes_m[0], 0.02, 1e-9);  // 2σ of 1 cm at the start
  EXPECT_GE(out[n - 1].centre_m.x(), params.stop_x_m);
  const BallState next = propagate(filter.ballistics, e.state, out[n - 1].t_s + params.dt_s);
  EXPECT_TRUE(next.position_m.x() < params.stop_x_m || next.position_m.z() < params.floor_z_m);
}

TEST(BallFunnel, NothingForAnInvalidOrRestingBallOrNoRoom) {
  const BallFilterParams filter;
  const FunnelParams params;
  std::array<FunnelSample, 10> out;
  EXPECT_EQ(project_funnel(filter, params, BallEstimate{}, out), 0u);
  BallEstimate resting = flying(0.01);
  resting.state.velocity_mps.setZero();
  EXPECT_EQ(project_funnel(filter, params, resting, out), 0u);
  EXPECT_EQ(project_funnel(filter, params, flying(0.01), std::span<FunnelSample>()), 0u);
  EXPECT_EQ(project_funnel(filter, params, flying(0.01), out), 10u);  // cut at the span's size
}

}  // namespace
}  // namespace leadtime::models
