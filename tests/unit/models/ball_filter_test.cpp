#include "shared/models/ball_filter.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <chrono>
#include <cmath>
#include <iostream>
#include <limits>
#include <random>
#include <vector>
#include <algorithm>

#include "shared/core/error.hpp"

namespace leadtime::models {
namespace {

using std::chrono::milliseconds;
using std::chrono::nanoseconds;

const BallState launch{Eigen::Vector3d(4.7, 0.0, 1.15), Eigen::Vector3d(-5.5, -0.2, 4.3)};
constexpr double sigma_m = 0.01;  // triangulation noise per axis

Eigen::Matrix3d point_covariance() {
  return sigma_m * sigma_m * Eigen::Matrix3d::Identity();
}

struct Track {
  BallFilter filter{BallFilterParams{}};
  std::mt19937 rng{7};
  std::normal_distribution<double> noise{0.0, sigma_m};

  // Measures the true flight every 20 ms (50 Hz) up to `until`.
  void measure(milliseconds until) {
    for (milliseconds t{0}; t <= until; t += milliseconds(20)) {
      const BallState truth = propagate(filter.params().ballistics, launch, std::chrono::duration<double>(t).count());
      const Eigen::Vector3d z = truth.position_m + Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
      (void)filter.update(t, z, point_covariance());
    }
  }
};

// 50 seeded throws measured for 0.3 s: the estimate then, and 0.5 s ahead
// without measurements, against the true flight.
TEST(BallFilter, ConvergesOnAThrowAndPredictsHalfASecondAhead) {
  std::vector<double> now_errors;
  std::vector<double> ahead_errors;
  int within_covariance = 0;
  for (unsigned seed = 1; seed <= 50; ++seed) {
    Track track;
    track.rng.seed(seed);
    track.measure(milliseconds(300));
    const BallEstimate& e = track.filter.estimate();
    ASSERT_TRUE(e.valid);
    const BallisticsParams& ballistics = track.filter.params().ballistics;
    now_errors.push_back((e.state.position_m - propagate(ballistics, launch, 0.3).position_m).norm());
    const BallEstimate ahead = predict_ball(track.filter.params(), e, milliseconds(800));
    const Eigen::Vector3d error = ahead.state.position_m - propagate(ballistics, launch, 0.8).position_m;
    ahead_errors.push_back(error.norm());
    // An honest covariance has the squared Mahalanobis distance of the
    // error under χ²(3)'s 99.9 % quantile, 16.27, all but once in a thousand.
    const double d2 = error.dot(ahead.covariance.block<3, 3>(0, 0).ldlt().solve(error));
    if (d2 < 16.27) ++within_covariance;
  }
  std::sort(now_errors.begin(), now_errors.end());
  std::sort(ahead_errors.begin(), ahead_errors.end());
  std::cout << "[ figures ] ball EKF, 50 throws, 15 points at 50 Hz with 1 cm noise: position error median "
            << now_errors[25] * 100 << " cm; 0.5 s ahead median " << ahead_errors[25] * 100 << " cm, p90 "
            << ahead_errors[45] * 100 << " cm; " << within_covariance << "/50 inside the predicted covariance\n";
  EXPECT_LT(now_errors[25], 0.01);
  EXPECT_LT(ahead_errors[25], 0.04);
  EXPECT_GE(within_covariance, 47);
}

// Without measurements the covariance only grows, the faster the longer ahead.
TEST(BallFilter, PredictionWithoutMeasurementsWidensTheCovariance) {
  Track track;
  track.measure(milliseconds(200));
  const BallEstimate& e = track.filter.estimate();
  double previous = e.covariance.block<3, 3>(0, 0).trace();
  for (int k = 1; k <= 10; ++k) {
    const BallEstimate ahead = predict_ball(track.filter.params(), e, e.time + milliseconds(50 * k));
    const double trace = ahead.covariance.block<3, 3>(0, 0).trace();
    EXPECT_GT(trace, previous) << k;
    previous = trace;
    const Eigen::SelfAdjointEigenSolver<BallCovariance> eig(ahead.covariance);
    EXPECT_GT(eig.eigenvalues().minCoeff(), 0.0);
  }
}

TEST(BallFilter, NonFiniteOrBadInputNeverReachesTheEstimate) {
  Track track;
  track.measure(milliseconds(100));
  const BallEstimate before = track.filter.estimate();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(track.filter.update(milliseconds(120), Eigen::Vector3d(nan, 0, 1), point_covariance()),
            BallUpdate::rejected_invalid);
  EXPECT_EQ(track.filter.update(milliseconds(120), Eigen::Vector3d(inf, 0, 1), point_covariance()),
            BallUpdate::rejected_invalid);
  Eigen::Matrix3d bad_r = point_covariance();
  bad_r(1, 1) = nan;
  EXPECT_EQ(track.filter.update(milliseconds(120), before.state.position_m, bad_r), BallUpdate::rejected_invalid);
  EXPECT_EQ(track.filter.update(milliseconds(120), before.state.position_m, -point_covariance()),
            BallUpdate::rejected_invalid);
  EXPECT_EQ(track.filter.update(milliseconds(50), before.state.position_m, point_covariance()),
            BallUpdate::rejected_old);
  const BallEstimate& after = track.filter.estimate();
  EXPECT_EQ(after.state.position_m, before.state.position_m);
  EXPECT_EQ(after.covariance, before.covariance);
  EXPECT_TRUE(after.covariance.allFinite());
}

TEST(BallFilter, AnOutlierIsGatedAndAPersistentJumpRestartsTheTrack) {
  Track track;
  track.measure(milliseconds(200));
  const Eigen::Vector3d far(0.0, 2.0, 0.5);
  EXPECT_EQ(track.filter.update(milliseconds(220), far, point_covariance()), BallUpdate::outlier);
  EXPECT_EQ(track.filter.update(milliseconds(240), far, point_covariance()), BallUpdate::outlier);
  EXPECT_EQ(track.filter.update(milliseconds(260), far, point_covariance()), BallUpdate::outlier);
  EXPECT_EQ(track.filter.update(milliseconds(280), far, point_covariance()), BallUpdate::restarted);
  EXPECT_EQ(track.filter.estimate().state.position_m, far);
  EXPECT_EQ(track.filter.estimate().state.velocity_mps, Eigen::Vector3d::Zero());
  track.filter.reset();
  EXPECT_FALSE(track.filter.estimate().valid);
  EXPECT_EQ(track.filter.update(milliseconds(300), far, point_covariance()), BallUpdate::started);
}

TEST(BallFilter, BadParametersAreRefusedNamingTheField) {
  BallFilterParams p;
  p.acceleration_noise_m2ps3 = 0.0;
  EXPECT_THROW(
      {
        try {
          BallFilter f(p);
        } catch (const Error& e) {
          EXPECT_STREQ(e.what(), "ball filter: acceleration_noise_m2ps3 must be a positive number");
          throw;
        }
      },
      Error);
  p = BallFilterParams{};
  p.ballistics.drag_per_m = -0.1;
  EXPECT_THROW(BallFilter{p}, Error);
  p = BallFilterParams{};
  p.outliers_before_restart = 0;
  EXPECT_THROW(BallFilter{p}, Error);
}

}  // namespace
}  // namespace leadtime::models
