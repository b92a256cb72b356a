#include "server/intent/endpoint_predictor.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

#include "shared/core/error.hpp"
#include "tests/subject/synthetic_operator.hpp"

namespace leadtime::intent {
namespace {

const Eigen::Vector3d home(0.15, -0.10, 1.35);

// Samples of one exact MJ reach, resting before and after.
std::vector<HandSample> sample(const MinimumJerkSum& motion, double rate_hz, double duration_s, double noise_m = 0.0,
                               std::uint64_t seed = 1) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0.0, noise_m > 0.0 ? noise_m : 1.0);
  std::vector<HandSample> out;
  for (int k = 0; k <= static_cast<int>(duration_s * rate_hz); ++k) {
    const double t = k / rate_hz;
    Eigen::Vector3d x = motion.evaluate(t).position_m;
    if (noise_m > 0.0) x += Eigen::Vector3d(n(rng), n(rng), n(rng));
    out.push_back({t, x});
  }
  return out;
}

MinimumJerkSum single_reach(const Eigen::Vector3d& goal, double start_s, double duration_s) {
  MinimumJerkSum m(home);
  EXPECT_TRUE(m.add({goal - home, start_s, duration_s}));
  return m;
}

// The prediction at the first sample at or after t_s.
struct Recorded {
  std::vector<double> times;
  std::vector<EndpointPrediction> out;
  [[nodiscard]] const EndpointPrediction& at(double t_s) const {
    const auto it = std::lower_bound(times.begin(), times.end(), t_s - 1e-9);
    return out[static_cast<std::size_t>(std::min<std::ptrdiff_t>(it - times.begin(), times.size() - 1))];
  }
};

Recorded run(EndpointPredictor& p, const std::vector<HandSample>& samples) {
  Recorded r;
  for (const HandSample& s : samples) {
    r.times.push_back(s.time_s);
    r.out.push_back(p.update(s));
  }
  return r;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}
double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

TEST(EndpointPredictor, CleanSingleReachEndpointWithinMillimetresAfterThePeak) {
  const Eigen::Vector3d goal(0.45, 0.11, 1.5);
  const MinimumJerkSum motion = single_reach(goal, 0.2, 0.4);  // peak at 0.4 s
  EndpointPredictor p;
  const Recorded r = run(p, sample(motion, 1000.0, 1.0));

  const EndpointPrediction& after = r.at(0.44);
  ASSERT_TRUE(after.available()) << to_string(after.status);
  EXPECT_EQ(after.phase, MotionPhase::decelerating);
  EXPECT_FALSE(after.from_predicted_peak);
  EXPECT_LT((after.endpoint_m - goal).norm(), 0.005);
  EXPECT_NEAR(after.end_time_s, 0.6, 0.01);
  EXPECT_EQ(after.sub_movements, 1u);
  // At the end, and at rest afterwards.
  EXPECT_LT((r.at(0.58).endpoint_m - goal).norm(), 0.003);
  EXPECT_LT((r.at(0.95).endpoint_m - goal).norm(), 0.001);
  EXPECT_EQ(r.at(0.95).phase, MotionPhase::idle);
  // Before moving: nothing.
  EXPECT_EQ(r.at(0.1).status, PredictionStatus::no_movement);
  EXPECT_EQ(r.at(0.001).status, PredictionStatus::too_few_samples);
  // The fitted first MJ is the reach.
  const MinimumJerkSum model = p.model();
  ASSERT_GE(model.size(), 1u);
  EXPECT_NEAR(model[0].start_s, 0.2, 0.01);
  EXPECT_NEAR(model[0].duration_s, 0.4, 0.02);
}

TEST(EndpointPredictor, BeforeThePeakAPredictionComesFromThePredictedPeakAndIsLessAccurate) {
  const Eigen::Vector3d goal(0.45, 0.11, 1.5);
  const MinimumJerkSum motion = single_reach(goal, 0.2, 0.4);
  EndpointPredictor p;
  const Recorded r = run(p, sample(motion, 1000.0, 1.0));
  // The first prediction comes before the peak (0.4 s), from the filter's
  // predicted peak.
  double first_s = -1.0;
  for (std::size_t i = 0; i < r.out.size(); ++i) {
    if (r.out[i].available()) {
      first_s = r.times[i];
      EXPECT_TRUE(r.out[i].from_predicted_peak);
      EXPECT_EQ(r.out[i].phase, MotionPhase::accelerating);
      break;
    }
  }
  ASSERT_GT(first_s, 0.0);
  EXPECT_LT(first_s, 0.4 - 0.01);
  EXPECT_GT(first_s, 0.3);
  const double before_m = (r.at(0.395).endpoint_m - goal).norm();
  const double after_m = (r.at(0.45).endpoint_m - goal).norm();
  EXPECT_TRUE(r.at(0.395).available());
  EXPECT_LT(before_m, 0.10);  // a useful hint of 0.42 m reach
  EXPECT_GT(before_m, after_m);
}

TEST(EndpointPredictor, NoisyReachesAt1kHzWithinTwoCentimetresAfterThePeak) {
  // Synthetic experts (tremor 0.3 mm at 8–12 Hz) with 0.5 mm sensor noise,
  // first reach alone; 40 seeded throws over the catching window.
  SyntheticOperatorParams op = SyntheticOperatorParams::for_skill(Skill::expert);
  op.max_corrections = 0;
  op.sensor_noise_m = 0.0005;
  EndpointPredictorParams pp;
  pp.filter.position_noise_m = 0.0005;
  EndpointPredictor p(pp);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> across(-0.3, 0.3);
  std::vector<double> after_peak_m, late_m;
  for (int i = 0; i < 40; ++i) {
    const ThrowCue cue{home, Eigen::Vector3d(0.45, -0.1 + across(rng), 1.35 + across(rng)), 0.0, 0.75};
    const SyntheticReach reach = synthesize_reach(op, cue, 1000.0, 1.2, 100 + i);
    const MinimumJerkSum::Component& c = reach.motion[0];
    p.reset();
    const Recorded r = run(p, reach.samples);
    const double peak_s = c.start_s + 0.5 * c.duration_s;
    const EndpointPrediction& a = r.at(peak_s + 0.05);
    ASSERT_TRUE(a.available()) << i << ": " << to_string(a.status);
    after_peak_m.push_back((a.endpoint_m - reach.motion.goal_m()).norm());
    late_m.push_back((r.at(c.start_s + c.duration_s - 0.05).endpoint_m - reach.motion.goal_m()).norm());
  }
  EXPECT_LT(median(after_peak_m), 0.02);
  EXPECT_LT(quantile(after_peak_m, 0.9), 0.04);
  EXPECT_LT(median(late_m), 0.005);
}

TEST(EndpointPredictor, XrControllerRateAndNoiseStillConverge) {
  // 90 Hz, 1.5 mm noise: the thresholds rise with the filter's noise.
  SyntheticOperatorParams op = SyntheticOperatorParams::for_skill(Skill::expert);
  op.max_corrections = 0;
  op.sensor_noise_m = 0.0015;
  EndpointPredictorParams pp;
  pp.filter.position_noise_m = 0.0015;
  EndpointPredictor p(pp);
  std::vector<double> late_m;
  std::size_t early_before_onset = 0;
  for (int i = 0; i < 30; ++i) {
    const ThrowCue cue{home, Eigen::Vector3d(0.45, 0.05 - 0.01 * i, 1.25 + 0.008 * i), 0.0, 0.75};
    const SyntheticReach reach = synthesize_reach(op, cue, 90.0, 1.2, 200 + i);
    const MinimumJerkSum::Component& c = reach.motion[0];
    p.reset();
    const Recorded r = run(p, reach.samples);
    for (std::size_t k = 0; k < r.out.size(); ++k)
      if (r.times[k] < c.start_s && r.out[k].available()) ++early_before_onset;
    late_m.push_back((r.at(c.start_s + c.duration_s - 0.05).endpoint_m - reach.motion.goal_m()).norm());
  }
  EXPECT_EQ(early_before_onset, 0u);  // noise at rest is not a reach
  EXPECT_LT(median(late_m), 0.02);
}

TEST(EndpointPredictor, ABumpTooSmallToBeAReachLeavesNoPredictionBehind) {
  // A small, quick motion of the hand from rest (its speed peaks below min_peak_speed_mps,
  // 0.15 m/s) may be fitted before its peak; once it is known to be a bump it is no reach, and
  // nothing of that fit may stay: with the hand at rest after it, no prediction is offered but
  // where the hand is. Motions of 1–2.2 cm in 0.15–0.35 s (peaks 0.05–0.15 m/s), at 1 kHz.
  int bumps = 0, fitted = 0, stale = 0;
  double worst_m = 0.0;
  for (double extent_m = 0.010; extent_m <= 0.0221; extent_m += 0.002) {
    for (double duration_s = 0.15; duration_s <= 0.351; duration_s += 0.05) {
      if (1.875 * extent_m / duration_s >= 0.15) continue;
      ++bumps;
      const double start_s = 0.3;
      const MinimumJerkSum motion = single_reach(home + Eigen::Vector3d(extent_m, 0.0, 0.0), start_s, duration_s);
      EndpointPredictor p;
      const Recorded r = run(p, sample(motion, 1000.0, 1.2));
      bool was_fitted = false;
      for (std::size_t i = 0; i < r.out.size(); ++i) {
        const EndpointPrediction& e = r.out[i];
        if (!e.available()) continue;
        if (r.times[i] < start_s + duration_s) {
          was_fitted = true;
          continue;
        }
        // At rest (the motion is over): an endpoint offered must be the hand.
        const double off_m = (e.endpoint_m - motion.evaluate(r.times[i]).position_m).norm();
        worst_m = std::max(worst_m, off_m);
        if (off_m > 0.002) ++stale;
      }
      if (was_fitted) ++fitted;
    }
  }
  ASSERT_GE(bumps, 10);
  EXPECT_GE(fitted, 1);  // some were fitted before their peak: the case this is about
  EXPECT_EQ(stale, 0) << "worst " << worst_m << " m off the resting hand";
}

TEST(EndpointPredictor, CorrectiveSubMovementAddsToThePreviousGoal) {
  const Eigen::Vector3d first_goal(0.45, 0.15, 1.45), corrected(0.45, 0.02, 1.55);
  MinimumJerkSum motion(home);
  ASSERT_TRUE(motion.add({first_goal - home, 0.2, 0.36}));
  ASSERT_TRUE(motion.retarget(corrected, 0.45, 0.25));  // 250 ms in, during the deceleration
  EndpointPredictor p;
  const Recorded r = run(p, sample(motion, 1000.0, 1.2));
  // Before the correction: the first reach's goal.
  EXPECT_LT((r.at(0.44).endpoint_m - first_goal).norm(), 0.01);
  EXPECT_EQ(r.at(0.44).sub_movements, 1u);
  // After the correction's own peak: the corrected goal.
  const EndpointPrediction& late = r.at(0.64);
  ASSERT_TRUE(late.available());
  EXPECT_GE(late.sub_movements, 2u);
  EXPECT_LT((late.endpoint_m - corrected).norm(), 0.02);
  EXPECT_NEAR(late.end_time_s, 0.7, 0.03);
}

// A drift too slow to be a sub-movement (peak 0.09 m/s, under the 0.12 m/s a
// correction needs) that goes on past the fitted end: the endpoint follows the
// hand there instead of staying at the first reach's goal, 2.5 cm away.
TEST(EndpointPredictor, AReachGoingOnPastTheFittedEndIsFollowedWhereTheHandIs) {
  const Eigen::Vector3d first_goal(0.45, 0.15, 1.45), drift(0.0, -0.025, 0.0);
  MinimumJerkSum motion(home);
  ASSERT_TRUE(motion.add({first_goal - home, 0.2, 0.36}));
  ASSERT_TRUE(motion.add({drift, 0.45, 0.5}));
  EndpointPredictor p;
  const std::vector<HandSample> samples = sample(motion, 1000.0, 1.3);
  const Recorded r = run(p, samples);
  // While the first reach lasts, its goal.
  ASSERT_TRUE(r.at(0.5).available());
  EXPECT_EQ(r.at(0.5).sub_movements, 1u);
  EXPECT_LT((r.at(0.5).endpoint_m - first_goal).norm(), 0.01);
  // Past its end the hand is still moving, and the endpoint is where it is.
  for (const double t : {0.7, 0.8, 0.9}) {
    const EndpointPrediction& e = r.at(t);
    ASSERT_TRUE(e.available()) << t;
    EXPECT_EQ(e.sub_movements, 1u) << "the drift is not a sub-movement at " << t;
    EXPECT_LT((e.endpoint_m - motion.evaluate(t).position_m).norm(), 0.004) << t;
  }
  // At rest, where it stopped: the drift's end, not the first goal.
  EXPECT_LT((r.at(1.25).endpoint_m - (first_goal + drift)).norm(), 0.002);
}

// The synthetic subjects' reaches (tests/subject/synthetic_operator.hpp: a first MJ off by the
// perception error, corrections, tremor, sensor noise) sampled at 100 Hz as a console's device
// sends them: however well or badly a sub-movement's start was fitted, the endpoint is where the
// hand is plus what the fits say remains, so it comes onto the hand as the reach ends, and it is
// nearer where the hand stops than the hand itself is while the reach goes on.
TEST(EndpointPredictor, AsAReachEndsTheEndpointComesOntoTheHand) {
  std::vector<double> near_end_m, mid_m, hand_mid_m;
  for (const Skill skill : {Skill::novice, Skill::intermediate, Skill::expert}) {
    for (std::uint64_t seed = 1; seed <= 40; ++seed) {
      std::mt19937_64 rng(seed * 7 + static_cast<std::uint64_t>(skill));
      std::uniform_real_distribution<double> u(-0.25, 0.25);
      ThrowCue cue;
      cue.hand_start_m = home;
      cue.catch_point_m = home + Eigen::Vector3d(0.05 * u(rng), u(rng), u(rng));
      cue.go_s = 0.5;
      cue.arrival_s = 0.65;
      const SyntheticReach reach = synthesize_reach(SyntheticOperatorParams::for_skill(skill), cue, 100.0, 1.6, seed);
      EndpointPredictor p;
      std::vector<HandSample> samples;
      for (double t = 0.0; t < cue.go_s - 1e-9; t += 0.01) samples.push_back({t, home});  // holding the device
      samples.insert(samples.end(), reach.samples.begin(), reach.samples.end());
      const Recorded r = run(p, samples);
      const Eigen::Vector3d stop = reach.motion.goal_m();
      const double end_s = reach.motion.end_s();
      const double mid_s = 0.5 * (reach.start_s + end_s) + 0.05;
      if (!r.at(end_s - 0.03).available() || !r.at(mid_s).available()) continue;
      near_end_m.push_back((r.at(end_s - 0.03).endpoint_m - stop).norm());
      mid_m.push_back((r.at(mid_s).endpoint_m - stop).norm());
      hand_mid_m.push_back((reach.motion.evaluate(mid_s).position_m - stop).norm());
    }
  }
  ASSERT_GT(near_end_m.size(), 100u);
  std::printf(
      "endpoint to where the hand stops: 30 ms before, median %.4f m, p90 %.4f m; halfway on, median %.4f m (the hand "
      "%.4f m)\n",
      median(near_end_m), quantile(near_end_m, 0.9), median(mid_m), median(hand_mid_m));
  EXPECT_LT(median(near_end_m), 0.003);
  EXPECT_LT(quantile(near_end_m, 0.9), 0.025);
  EXPECT_LT(median(mid_m), 0.6 * median(hand_mid_m));
}

TEST(EndpointPredictor, RefusesBadSamplesWithTheReasonAndKeepsPredicting) {
  const Eigen::Vector3d goal(0.45, 0.11, 1.5);
  const MinimumJerkSum motion = single_reach(goal, 0.2, 0.4);
  const std::vector<HandSample> samples = sample(motion, 1000.0, 1.0);
  EndpointPredictor clean_predictor;
  const Recorded clean = run(clean_predictor, samples);
  EndpointPredictor p;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  double worst_m = 0.0, worst_difference_m = 0.0;
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const HandSample& s = samples[k];
    if (k == 300 || k == 450) {  // accelerating and decelerating: a burst of bad samples
      const EndpointPrediction a = p.update({s.time_s, Eigen::Vector3d(nan, 0.0, 1.0)});
      EXPECT_FALSE(a.sample_accepted);
      EXPECT_FALSE(a.available());
      EXPECT_EQ(a.status, PredictionStatus::position_not_finite);
      const EndpointPrediction b = p.update({s.time_s - 0.01, s.position_m});
      EXPECT_EQ(b.status, PredictionStatus::time_not_increasing);
      EXPECT_FALSE(b.sample_accepted);
      const EndpointPrediction c = p.update({s.time_s + 0.0002, s.position_m + Eigen::Vector3d(10.0, 0.0, 0.0)});
      EXPECT_EQ(c.status, PredictionStatus::position_absurd);
      const EndpointPrediction d = p.update({s.time_s + 0.0004, s.position_m + Eigen::Vector3d(0.0, 0.6, 0.0)});
      EXPECT_EQ(d.status, PredictionStatus::position_absurd);  // 0.6 m in 1.4 ms
      EXPECT_STREQ(to_string(d.status), "position absurd");
      const EndpointPrediction e = p.update({std::numeric_limits<double>::infinity(), s.position_m});
      EXPECT_EQ(e.status, PredictionStatus::time_not_increasing);
    }
    const EndpointPrediction o = p.update(s);
    EXPECT_TRUE(o.sample_accepted) << k;
    // The refused samples never reached the filter: the same predictions.
    ASSERT_EQ(o.status, clean.out[k].status) << k;
    if (o.available()) {
      worst_difference_m = std::max(worst_difference_m, (o.endpoint_m - clean.out[k].endpoint_m).norm());
      if (s.time_s >= 0.44) worst_m = std::max(worst_m, (o.endpoint_m - goal).norm());
    }
  }
  EXPECT_LT(worst_difference_m, 1e-12);
  EXPECT_LT(worst_m, 0.005);  // never a wild endpoint
}

TEST(EndpointPredictor, TooFewSamplesThenRestartAfterASilence) {
  EndpointPredictor p;
  for (int k = 0; k < 7; ++k) {
    const EndpointPrediction o = p.update({0.001 * k, home});
    EXPECT_EQ(o.status, PredictionStatus::too_few_samples) << k;
    EXPECT_TRUE(o.sample_accepted);
  }
  EXPECT_EQ(p.update({0.007, home}).status, PredictionStatus::no_movement);
  // A second of silence: the filter starts over.
  EXPECT_EQ(p.update({1.5, home}).status, PredictionStatus::too_few_samples);
}

TEST(EndpointPredictor, ADeviceThatReallyMovedIsFollowedAfterRepeatedJumps) {
  EndpointPredictorParams params;
  params.restart_after_jumps = 5;
  EndpointPredictor p(params);
  double t = 0.0;
  for (int k = 0; k < 20; ++k, t += 0.001) (void)p.update({t, home});
  const Eigen::Vector3d moved = home + Eigen::Vector3d(0.0, 0.5, 0.0);  // re-centred
  for (int k = 0; k < 4; ++k, t += 0.001) EXPECT_EQ(p.update({t, moved}).status, PredictionStatus::position_absurd);
  EXPECT_TRUE(p.update({t, moved}).sample_accepted);
}

TEST(EndpointPredictor, ParamsAreValidatedNamingTheField) {
  EndpointPredictorParams params;
  params.history_capacity = 4;
  try {
    EndpointPredictor p(params);
    FAIL() << "accepted a 4-sample history";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("history_capacity"), std::string::npos) << e.what();
  }
  params = {};
  params.max_duration_s = 0.05;
  EXPECT_THROW(validate(params), Error);
  params = {};
  params.max_prediction_reach_m = 0.0;
  try {
    validate(params);
    FAIL() << "accepted a zero prediction reach";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("max_prediction_reach_m"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace leadtime::intent
