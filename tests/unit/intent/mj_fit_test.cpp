#include "server/intent/mj_fit.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

#include "server/experiments/intent_analysis.hpp"
#include "shared/core/error.hpp"
#include "tests/subject/synthetic_operator.hpp"

namespace leadtime::intent {
namespace {

// Two overlapping components, as thesis Fig. 4.12: a first reach and a
// correction starting 300 ms later, during its deceleration.
const std::vector<SpeedComponent> truth = {{0.20, 0.60, 1.40}, {0.50, 0.80, 0.50}};

void profile(double noise_mps, std::vector<double>& t, std::vector<double>& v) {
  std::mt19937_64 rng(9);
  std::normal_distribution<double> n(0.0, noise_mps > 0.0 ? noise_mps : 1.0);
  for (int k = 0; k <= 1000; ++k) {
    t.push_back(0.001 * k);
    v.push_back(speed_profile_mps(truth, 0.001 * k) + (noise_mps > 0.0 ? n(rng) : 0.0));
  }
}

TEST(MjFit, GaussNewtonRecoversTwoSuperposedComponents) {
  std::vector<double> t, v;
  profile(0.02, t, v);
  // Starting guesses off by 30–60 ms and 15–20 %.
  const SpeedFit fit = fit_speed_profile(t, v, {{0.17, 0.65, 1.2}, {0.54, 0.86, 0.6}});
  ASSERT_EQ(fit.components.size(), 2u);
  EXPECT_TRUE(fit.converged);
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_NEAR(fit.components[k].start_s, truth[k].start_s, 0.005) << k;
    EXPECT_NEAR(fit.components[k].end_s, truth[k].end_s, 0.005) << k;
    EXPECT_NEAR(fit.components[k].peak_speed_mps, truth[k].peak_speed_mps, 0.02) << k;
  }
  EXPECT_LT(fit.rms_residual_mps, 0.021);  // down to the noise
  const SpeedComponent& first = first_mj(fit);
  EXPECT_NEAR(first.duration_s(), 0.4, 0.01);
  EXPECT_NEAR(first.extent_m(), 1.4 * 0.4 / 1.875, 0.01);
}

TEST(MjFit, InitialGuessFindsBothPeaksAndTheFitFinishesFromIt) {
  std::vector<double> t, v;
  profile(0.0, t, v);
  const std::vector<SpeedComponent> guess = initial_guess(t, v, 2);
  ASSERT_EQ(guess.size(), 2u);
  const SpeedFit fit = fit_speed_profile(t, v, guess);
  EXPECT_LT(fit.rms_residual_mps, 1e-4);
  EXPECT_NEAR(fit.components[0].start_s, 0.20, 1e-3);
  EXPECT_NEAR(fit.components[1].start_s, 0.50, 1e-3);
}

// A reach over a slow drift of the hand (a floor of 0.03 m/s under the
// speed): unbounded, a second component takes the floor as one bell
// thousands of seconds wide; bounded, it is no longer than the bound, and
// the reach keeps its own start, end and peak.
TEST(MjFit, ADriftUnderTheReachIsNoLongerThanTheBound) {
  const std::vector<SpeedComponent> one_reach{{0.3, 0.7, 0.4}};
  std::vector<double> t, v;
  for (int k = 0; k <= 100; ++k) {
    t.push_back(0.01 * k);
    v.push_back(0.03 + speed_profile_mps(one_reach, 0.01 * k));
  }
  double longest = 0.0;
  for (const SpeedComponent& c : fit_speed_profile(t, v, initial_guess(t, v, 2)).components)
    longest = std::max(longest, c.duration_s());
  EXPECT_GT(longest, 100.0);  // unbounded
  SpeedFitOptions options;
  options.max_duration_s = 1.5;
  const SpeedFit bounded = fit_speed_profile(t, v, initial_guess(t, v, 2), options);
  ASSERT_EQ(bounded.components.size(), 2u);
  for (const SpeedComponent& c : bounded.components) EXPECT_LE(c.duration_s(), 1.5 + 1e-12);
  const SpeedComponent& drift = bounded.components[0];
  const SpeedComponent& fitted = bounded.components[1];
  EXPECT_LT(drift.start_s, 0.0);  // begins before the data: not a reach in it
  EXPECT_NEAR(fitted.start_s, 0.3, 0.02);
  EXPECT_NEAR(fitted.end_s, 0.7, 0.02);
  EXPECT_NEAR(fitted.peak_speed_mps, 0.4, 0.02);
  // A guess longer than the bound is shortened about its middle; a bound below the minimum is refused.
  const SpeedFit from_long = fit_speed_profile(t, v, {{-5.0, 5.0, 0.1}, {0.25, 0.75, 0.3}}, options);
  for (const SpeedComponent& c : from_long.components) EXPECT_LE(c.duration_s(), 1.5 + 1e-12);
  options.max_duration_s = 0.01;
  EXPECT_THROW((void)fit_speed_profile(t, v, initial_guess(t, v, 1), options), Error);
}

// A long, low component under a reach (starting first, peaking after it) is not the first MJ; below
// the share of the largest peak a component is not a candidate at all.
TEST(MjFit, TheFirstMjIsTheEarliestPeakOfTheComponentsLargeEnough) {
  SpeedFit fit;
  fit.components = {{0.144, 0.787, 0.28}, {0.291, 0.539, 1.01}, {0.05, 0.25, 0.10}};
  EXPECT_DOUBLE_EQ(first_mj(fit, 0.25).start_s, 0.291);  // the low bell peaks at 0.466 s, the reach at 0.415 s
  EXPECT_DOUBLE_EQ(first_mj(fit).start_s, 0.05);         // every component a candidate: the small one peaks first
  EXPECT_THROW((void)first_mj(fit, 1.5), Error);
  EXPECT_THROW((void)first_mj(SpeedFit{}), Error);
  server::experiments::AnalysisParams bad;
  bad.min_component_fraction = -0.1;
  EXPECT_THROW(server::experiments::validate(bad), Error);
}

TEST(MjFit, ImprovementFactorAndRelativeInaccuracy) {
  EXPECT_DOUBLE_EQ(improvement_factor(0.2, 0.0), 1.0);   // perfect
  EXPECT_DOUBLE_EQ(improvement_factor(0.2, 0.2), 0.0);   // no better than the hand
  EXPECT_DOUBLE_EQ(improvement_factor(0.2, 0.3), -0.5);  // worse
  EXPECT_DOUBLE_EQ(relative_inaccuracy(0.03, 0.3), 0.1);
  EXPECT_THROW((void)improvement_factor(0.0, 0.1), Error);
  EXPECT_THROW((void)relative_inaccuracy(0.1, 0.0), Error);
}

TEST(MjFit, MjPredictionBeatsExtrapolationFrom70PercentOfTheMotion) {
  SyntheticOperatorParams p = SyntheticOperatorParams::for_skill(Skill::expert);
  p.max_corrections = 0;
  const ThrowCue cue{Eigen::Vector3d(0.15, -0.1, 1.35), Eigen::Vector3d(0.45, 0.12, 1.5), 0.0, 0.75};
  const SyntheticReach r = synthesize_reach(p, cue, 1000.0, 1.2, 3);
  const SpeedComponent first{r.motion[0].start_s, r.motion[0].start_s + r.motion[0].duration_s, 0.0};
  const ExtrapolationErrors at_70 = extrapolation_errors(r.samples, first, 0.7);
  ASSERT_TRUE(at_70.mj_available);
  EXPECT_LT(at_70.mj_m, 0.03);
  EXPECT_LT(at_70.mj_m, at_70.first_m);
  EXPECT_LT(at_70.mj_m, at_70.second_m);
  EXPECT_GT(at_70.zeroth_m, 0.05);  // the hand itself is still 6 cm off
  // Near the end all agree.
  const ExtrapolationErrors at_end = extrapolation_errors(r.samples, first, 1.0);
  EXPECT_LT(at_end.zeroth_m, 0.002);
  EXPECT_LT(at_end.mj_m, 0.005);
}

TEST(MjFit, BadInputIsRefusedNamingWhatIsWrong) {
  std::vector<double> t = {0.0, 0.1, 0.2}, v = {0.0, 1.0};
  EXPECT_THROW((void)fit_speed_profile(t, v, {{0.0, 0.2, 1.0}}), Error);
  v.push_back(0.0);
  EXPECT_THROW((void)fit_speed_profile(t, v, {{0.2, 0.1, 1.0}}), Error);                   // ends before it starts
  EXPECT_THROW((void)fit_speed_profile(t, v, {{0.0, 0.1, 1.0}, {0.1, 0.2, 1.0}}), Error);  // 3 samples, 6 unknowns
}

}  // namespace
}  // namespace leadtime::intent
