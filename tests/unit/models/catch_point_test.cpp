#include "shared/models/catch_point.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <iostream>
#include <random>

namespace leadtime::models {
namespace {

using std::chrono::milliseconds;

// A throw from the launcher through (y -0.10, z 1.35) at the can's plane
// after 0.81 s (shared/data/throw-patterns/catching-window.throws).
BallState launch() {
  const double az = (180.0 + 1.348) * M_PI / 180.0;
  const double el = 38.0 * M_PI / 180.0;
  const double v = 6.985;
  return {Eigen::Vector3d(4.7, 0.0, 1.15),
          v * Eigen::Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el))};
}

BallEstimate exact(const BallState& s) {
  BallEstimate e;
  e.valid = true;
  e.state = s;
  e.covariance = BallCovariance::Identity() * 1e-6;
  return e;
}

TEST(CatchPoint, TheExactFlightCrossesTheWindowWhereAndWhenTheModelSays) {
  const BallFilterParams filter;
  const auto point = choose_catch_point(filter, CatchWindow{}, exact(launch()));
  ASSERT_TRUE(point.has_value());
  EXPECT_TRUE(point->inside_window);
  EXPECT_NEAR(point->position_m.x(), 0.45, 1e-12);
  EXPECT_NEAR(point->position_m.y(), -0.10, 0.005);
  EXPECT_NEAR(point->position_m.z(), 1.35, 0.005);
  EXPECT_NEAR(point->time_to_go_s, 0.81, 0.01);
  const BallState there = propagate(filter.ballistics, launch(), point->time_to_go_s);
  EXPECT_LT((there.position_m - point->position_m).norm(), 1e-4);
  EXPECT_LT(point->ball_velocity_mps.x(), 0.0);
}

// The estimate improves with every measurement: the chosen point converges
// on the true crossing, re-planned each time.
TEST(CatchPoint, ReplannedOnEachEstimateItConvergesOnTheTrueCrossing) {
  const BallFilterParams params;
  BallFilter filter(params);
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.01);
  const auto exact_point = choose_catch_point(params, CatchWindow{}, exact(launch()));
  ASSERT_TRUE(exact_point.has_value());
  const Eigen::Vector3d truth = exact_point->position_m;
  double error_at_300ms = 0.0;
  double error_at_500ms = 0.0;
  for (milliseconds t{0}; t <= milliseconds(500); t += milliseconds(20)) {
    const BallState s = propagate(params.ballistics, launch(), std::chrono::duration<double>(t).count());
    (void)filter.update(t, s.position_m + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)),
                        1e-4 * Eigen::Matrix3d::Identity());
    if (t < milliseconds(100)) continue;
    const auto point = choose_catch_point(params, CatchWindow{}, filter.estimate());
    ASSERT_TRUE(point.has_value()) << t.count() << " ms";
    const double error = (point->position_m - truth).norm();
    if (t == milliseconds(300)) error_at_300ms = error;
    if (t == milliseconds(500)) error_at_500ms = error;
  }
  std::cout << "[ figures ] catch point error: " << error_at_300ms * 100 << " cm after 0.3 s of flight, "
            << error_at_500ms * 100 << " cm after 0.5 s\n";
  EXPECT_LT(error_at_300ms, 0.06);
  EXPECT_LT(error_at_500ms, 0.03);
}

TEST(CatchPoint, OutsideTheWindowTheNearestPointOfItAndHowFarOff) {
  BallState wide = launch();
  wide.velocity_mps.y() -= 1.0;  // ends up far to the right
  const auto point = choose_catch_point(BallFilterParams{}, CatchWindow{}, exact(wide));
  ASSERT_TRUE(point.has_value());
  EXPECT_FALSE(point->inside_window);
  EXPECT_NEAR(point->position_m.y(), -0.40, 1e-12);
  EXPECT_GT(point->miss_m, 0.3);
}

TEST(CatchPoint, NothingForABallGoingAwayPastTheWindowOrInvalid) {
  const BallFilterParams filter;
  BallState away = launch();
  away.velocity_mps.x() = 3.0;
  EXPECT_FALSE(choose_catch_point(filter, CatchWindow{}, exact(away)).has_value());
  BallState past = launch();
  past.position_m.x() = 0.2;
  EXPECT_FALSE(choose_catch_point(filter, CatchWindow{}, exact(past)).has_value());
  EXPECT_FALSE(choose_catch_point(filter, CatchWindow{}, BallEstimate{}).has_value());
  BallEstimate nan = exact(launch());
  nan.state.velocity_mps.z() = std::nan("");
  EXPECT_FALSE(choose_catch_point(filter, CatchWindow{}, nan).has_value());
  CatchWindow short_horizon;
  short_horizon.horizon_s = 0.2;
  EXPECT_FALSE(choose_catch_point(filter, short_horizon, exact(launch())).has_value());
}

}  // namespace
}  // namespace leadtime::models
