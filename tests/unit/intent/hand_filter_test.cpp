#include "server/intent/hand_filter.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "server/intent/minimum_jerk.hpp"

namespace leadtime::intent {
namespace {

TEST(HandFilter, FollowsAnMjReachsVelocityAt1kHz) {
  const MinimumJerk reach{Eigen::Vector3d(0.15, -0.1, 1.35), Eigen::Vector3d(0.45, 0.1, 1.5), 0.2, 0.4};
  HandFilterParams p;
  p.position_noise_m = 0.0003;
  HandFilter f(p);
  f.reset(reach.start_m);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, 0.0003);
  double worst_mps = 0.0, squares = 0.0;
  int counted = 0;
  for (int k = 1; k <= 800; ++k) {
    const double t = 0.001 * k;
    const Eigen::Vector3d measured =
        evaluate(reach, t).position_m + Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    f.update(0.001, measured);
    if (t <= 0.05) continue;
    const double error = (f.state().velocity_mps() - evaluate(reach, t).velocity_mps).norm();
    worst_mps = std::max(worst_mps, error);
    squares += error * error;
    ++counted;
  }
  // Peak speed 1.9 m/s: the velocity is off by about 2 % of it (rms) and
  // under 5 % anywhere (the default snap PSD follows sharp reaches closely,
  // so some of the noise gets through).
  EXPECT_LT(std::sqrt(squares / counted), 0.045);
  EXPECT_LT(worst_mps, 0.095);
  EXPECT_LT((f.state().position_m() - reach.goal_m).norm(), 0.001);
  EXPECT_GT(f.velocity_sigma_mps(), 0.0);
}

TEST(HandFilter, PredictsTheSpeedPeakFromTheMjState) {
  const MinimumJerk reach{Eigen::Vector3d::Zero(), Eigen::Vector3d(0.3, 0.2, 0.0), 0.0, 0.4};
  // 40 ms before the peak, the exact state's constant-jerk extrapolation
  // puts it within 5 ms (43.6 ms: a + j·h = 0 with τ = 0.4, exactly).
  const KinematicPoint k = evaluate(reach, 0.16);
  const double h = time_to_speed_peak_s(k.velocity_mps, k.acceleration_mps2, k.jerk_mps3, 0.3);
  EXPECT_NEAR(h, 0.04, 0.005);
  // 80 ms before, it says later than the truth (the jerk is not constant).
  const KinematicPoint early = evaluate(reach, 0.12);
  EXPECT_GT(time_to_speed_peak_s(early.velocity_mps, early.acceleration_mps2, early.jerk_mps3, 0.3), 0.1);
  // Decelerating: no peak ahead.
  const KinematicPoint late = evaluate(reach, 0.3);
  EXPECT_LT(time_to_speed_peak_s(late.velocity_mps, late.acceleration_mps2, late.jerk_mps3, 0.3), 0.0);
}

}  // namespace
}  // namespace leadtime::intent
