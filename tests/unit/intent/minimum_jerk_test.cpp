#include "server/intent/minimum_jerk.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace leadtime::intent {
namespace {

const MinimumJerk reach{Eigen::Vector3d(0.1, -0.2, 1.3), Eigen::Vector3d(0.4, 0.1, 1.5), 0.25, 0.4};

TEST(MinimumJerk, SpeedPeaksAt1875TimesDistanceOverDurationAtMidTime) {
  const double d = reach.distance_m();
  EXPECT_NEAR(reach.peak_speed_mps(), 1.875 * d / 0.4, 1e-12);
  const double mid = reach.start_s + 0.2;
  EXPECT_NEAR(tangential_speed_mps(reach, mid), 1.875 * d / 0.4, 1e-12);
  // Nowhere faster than at mid-time.
  for (double t = reach.start_s; t <= reach.end_s(); t += 0.001)
    EXPECT_LE(tangential_speed_mps(reach, t), tangential_speed_mps(reach, mid) + 1e-12);
}

TEST(MinimumJerk, SpeedProfileIsSymmetricAboutMidTime) {
  const double mid = reach.start_s + 0.2;
  for (double x = 0.0; x <= 0.2; x += 0.0125)
    EXPECT_NEAR(tangential_speed_mps(reach, mid - x), tangential_speed_mps(reach, mid + x), 1e-12) << x;
  // Half the distance is covered at mid-time (eq. 4.3: s(0.5) = 0.5).
  EXPECT_NEAR((evaluate(reach, mid).position_m - reach.start_m).norm(), 0.5 * reach.distance_m(), 1e-12);
}

TEST(MinimumJerk, StartsAndEndsAtRestAndHoldsOutsideTheInterval) {
  for (double t : {reach.start_s - 1.0, reach.start_s}) {
    const KinematicPoint k = evaluate(reach, t);
    EXPECT_LT((k.position_m - reach.start_m).norm(), 1e-12);
    EXPECT_LT(k.velocity_mps.norm(), 1e-12);
    EXPECT_LT(k.acceleration_mps2.norm(), 1e-9);
  }
  for (double t : {reach.end_s(), reach.end_s() + 2.0}) {
    const KinematicPoint k = evaluate(reach, t);
    EXPECT_LT((k.position_m - reach.goal_m).norm(), 1e-12);
    EXPECT_LT(k.velocity_mps.norm(), 1e-12);
    EXPECT_LT(k.acceleration_mps2.norm(), 1e-9);
  }
}

TEST(MinimumJerk, DerivativesAgreeWithFiniteDifferences) {
  constexpr double h = 1e-6;
  for (double t = reach.start_s + 0.01; t < reach.end_s() - 0.01; t += 0.037) {
    const KinematicPoint k = evaluate(reach, t);
    const KinematicPoint before = evaluate(reach, t - h), after = evaluate(reach, t + h);
    EXPECT_LT((k.velocity_mps - (after.position_m - before.position_m) / (2 * h)).norm(), 1e-6);
    EXPECT_LT((k.acceleration_mps2 - (after.velocity_mps - before.velocity_mps) / (2 * h)).norm(), 1e-5);
    EXPECT_LT((k.jerk_mps3 - (after.acceleration_mps2 - before.acceleration_mps2) / (2 * h)).norm(), 1e-3);
  }
}

TEST(MinimumJerkSum, CorrectionAddsItsDisplacementToTheOldGoal) {
  const Eigen::Vector3d start(0.1, -0.2, 1.3), first_goal(0.4, 0.1, 1.5), new_goal(0.45, 0.02, 1.42);
  MinimumJerkSum sum(start);
  ASSERT_TRUE(sum.add({first_goal - start, 0.2, 0.4}));
  ASSERT_TRUE(sum.retarget(new_goal, 0.35, 0.25));  // mid-motion, 150 ms in
  ASSERT_EQ(sum.size(), 2u);
  EXPECT_LT((sum[1].displacement_m - (new_goal - first_goal)).norm(), 1e-12);
  EXPECT_LT((sum.goal_m() - new_goal).norm(), 1e-12);
  EXPECT_NEAR(sum.end_s(), 0.6, 1e-12);
  // It gets there and rests.
  const KinematicPoint end = sum.evaluate(0.6);
  EXPECT_LT((end.position_m - new_goal).norm(), 1e-12);
  EXPECT_LT(end.velocity_mps.norm(), 1e-12);
  // Zero initial position, velocity and acceleration: no jump where it starts.
  const KinematicPoint before = sum.evaluate(0.35 - 1e-7), after = sum.evaluate(0.35 + 1e-7);
  EXPECT_LT((after.position_m - before.position_m).norm(), 1e-6);
  EXPECT_LT((after.velocity_mps - before.velocity_mps).norm(), 1e-5);
  EXPECT_LT((after.acceleration_mps2 - before.acceleration_mps2).norm(), 1e-3);
  // Before the correction the sum is the first reach alone.
  const MinimumJerk first{start, first_goal, 0.2, 0.4};
  EXPECT_LT((sum.evaluate(0.3).position_m - evaluate(first, 0.3).position_m).norm(), 1e-12);
}

TEST(MinimumJerkSum, RefusesWhenFullOrWithoutDuration) {
  MinimumJerkSum sum(Eigen::Vector3d::Zero());
  EXPECT_FALSE(sum.add({Eigen::Vector3d(0.1, 0.0, 0.0), 0.0, 0.0}));
  EXPECT_FALSE(sum.add({Eigen::Vector3d(0.1, 0.0, 0.0), 0.0, -0.1}));
  for (std::size_t i = 0; i < MinimumJerkSum::component_limit; ++i)
    EXPECT_TRUE(sum.add({Eigen::Vector3d(0.01, 0.0, 0.0), 0.1 * static_cast<double>(i), 0.2}));
  EXPECT_FALSE(sum.add({Eigen::Vector3d(0.01, 0.0, 0.0), 1.0, 0.2}));
  EXPECT_NEAR(sum.goal_m().x(), 0.08, 1e-12);
}

}  // namespace
}  // namespace leadtime::intent
