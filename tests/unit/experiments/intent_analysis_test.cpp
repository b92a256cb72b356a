#include "server/experiments/intent_analysis.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "server/experiments/study_analysis.hpp"
#include "tests/subject/synthetic_operator.hpp"

namespace leadtime::server::experiments {
namespace {

using intent::SyntheticOperatorParams;
using intent::ThrowCue;

// A calm expert: one MJ reach to the true catch point, no tremor or noise.
SyntheticOperatorParams exact_expert() {
  SyntheticOperatorParams p = SyntheticOperatorParams::for_skill(intent::Skill::expert);
  p.reaction_sigma_s = 0.0;
  p.duration_sigma_fraction = 0.0;
  p.end_before_arrival_sigma_s = 0.0;
  p.perception_sigma_m = 0.0;
  p.max_corrections = 0;
  p.tremor_amplitude_m = 0.0;
  p.sensor_noise_m = 0.0;
  return p;
}

// A ball flying straight at constant speed through `through` at `at_s`,
// from `from_m` away, estimated at 50 Hz from go until 0.2 s after.
std::vector<intent::TimedPoint> straight_ball(const Eigen::Vector3d& through, const Eigen::Vector3d& from_m, double go_s,
                                              double at_s) {
  std::vector<intent::TimedPoint> ball;
  const Eigen::Vector3d v = (through - (through + from_m)) / (at_s - go_s);
  for (double t = go_s; t <= at_s + 0.2 + 1e-9; t += 0.02) ball.push_back({t, through + v * (t - at_s)});
  return ball;
}

struct Made {
  RecordedTrial trial;
  intent::SyntheticReach reach;
};

Made make_trial(std::int64_t id, const std::string& subject, const std::string& system, bool caught,
                const SyntheticOperatorParams& p, const ThrowCue& cue, const Eigen::Vector3d& ball_from,
                std::uint64_t seed) {
  Made m;
  m.reach = intent::synthesize_reach(p, cue, 1000.0, cue.arrival_s + 0.4, seed);
  m.trial.trial_id = id;
  m.trial.subject_id = id;
  m.trial.subject_code = subject;
  m.trial.system = system;
  m.trial.caught = caught;
  m.trial.hand = m.reach.samples;
  m.trial.ball = straight_ball(cue.catch_point_m, ball_from, cue.go_s, cue.go_s + cue.arrival_s);
  return m;
}

const ThrowCue cue{Eigen::Vector3d(0.10, -0.15, 1.30), Eigen::Vector3d(0.35, 0.10, 1.45), 1.0, 0.80};
const Eigen::Vector3d from_front(3.0, 0.0, 0.4);

TEST(IntentAnalysis, SingleExpertReachGivesItsOwnDurationExtentAndANearZeroR) {
  const Made m = make_trial(1, "S1", "A", true, exact_expert(), cue, from_front, 3);
  ASSERT_EQ(m.reach.motion.size(), 1u);
  const double true_duration = m.reach.motion[0].duration_s;
  const double true_extent = m.reach.motion[0].displacement_m.norm();
  const TrialAnalysis a = analyze_trial(m.trial, AnalysisParams{});
  ASSERT_TRUE(a.skipped.empty()) << a.skipped;
  EXPECT_NEAR(a.go_s, cue.go_s, 1e-9);
  EXPECT_NEAR(a.impact_s, cue.go_s + cue.arrival_s, 0.021);  // the ball's 50 Hz
  ASSERT_TRUE(a.first.has_value()) << a.fit_missing;
  EXPECT_NEAR(a.first->duration_s(), true_duration, 0.03 * true_duration);
  EXPECT_NEAR(a.first->extent_m(), true_extent, 0.03 * true_extent);
  EXPECT_NEAR(a.first->start_s, m.reach.motion[0].start_s, 0.015);
  // The peak of the resampled speed is 1.875·D/T within the differencing's smoothing.
  EXPECT_NEAR(a.peak_speed_mps, 1.875 * true_extent / true_duration, 0.03 * a.peak_speed_mps);

  // d_i: the hand at go to the ball's straight line; d_c: the reach ends on it.
  const Eigen::Vector3d dir = from_front.normalized();
  const Eigen::Vector3d off = cue.hand_start_m - cue.catch_point_m;
  const double d_i = (off - off.dot(dir) * dir).norm();
  EXPECT_NEAR(a.initial_distance_m, d_i, 1e-6);
  ASSERT_TRUE(a.r.has_value());
  EXPECT_LT(*a.r, 0.02);
  EXPECT_LT(a.closest_distance_m, 0.005);

  // Eq. 4.4 at the peak: the prediction is within 1 cm, the hand still 15 cm away.
  ASSERT_TRUE(a.k_peak.has_value()) << a.k_missing;
  ASSERT_TRUE(a.k_peak->k.has_value());
  EXPECT_GT(*a.k_peak->k, 0.9);
  EXPECT_GT(a.k_peak->distance_m, 0.10);
  EXPECT_LT(a.k_peak->prediction_error_m, 0.01);
  // The detection, as the live stage makes it, comes earlier, from the peak's
  // forecast, already within 10 cm of the path but less accurate.
  ASSERT_TRUE(a.k_detection.has_value());
  EXPECT_LE(a.k_detection->at_s, a.k_peak->at_s);
  EXPECT_GT(*a.k_detection->k, 0.5);
  ASSERT_TRUE(a.detection_remaining_ball_m.has_value());
  EXPECT_GT(*a.detection_remaining_ball_m, 0.5);
}

TEST(IntentAnalysis, CorrectedReachIsFittedWithTwoComponentsAndTheFirstIsTheReach) {
  // A first reach a few cm off, corrected 200 ms after it began (as Fig. 4.11b, smaller).
  SyntheticOperatorParams p = exact_expert();
  p.perception_sigma_m = 0.03;
  p.max_corrections = 1;
  p.correction_threshold_m = 0.0;
  p.correction_spacing_min_s = 0.20;
  p.correction_spacing_max_s = 0.20;
  p.correction_residual_fraction = 0.0;
  const Made m = make_trial(6, "S1", "A", true, p, cue, from_front, 21);
  ASSERT_EQ(m.reach.motion.size(), 2u);
  const TrialAnalysis a = analyze_trial(m.trial, AnalysisParams{});
  ASSERT_TRUE(a.first.has_value()) << a.fit_missing;
  EXPECT_EQ(a.components.size(), 2u);
  const double true_duration = m.reach.motion[0].duration_s;
  EXPECT_NEAR(a.first->duration_s(), true_duration, 0.10 * true_duration);
  EXPECT_NEAR(a.first->start_s, m.reach.motion[0].start_s, 0.02);
  EXPECT_NEAR(a.components[1].start_s, m.reach.motion[1].start_s, 0.02);  // the correction
  EXPECT_LT(a.fit_rms_mps, 0.05 * a.peak_speed_mps);
}

// The synthetic novices' and intermediates' reaches at the console's 100 Hz, with their noise,
// tremor and corrections (those begun the wrong way left out: two components cannot give three
// sub-movements): the first MJ is the reach's own first sub-movement. A fit that lays a long, low
// component under the reach and its correction had that component, which starts earlier but
// peaks later, taken for the first MJ: up to 0.40 s longer than the reach, 0.045 s RMS.
TEST(IntentAnalysis, TheFirstMjIsTheFirstSubMovementNotALowComponentUnderTheReach) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Eigen::Vector3d home(0.0, 0.0, 1.2);
  double sum_sq = 0.0, worst = 0.0;
  int n = 0, missing = 0;
  for (const intent::Skill skill : {intent::Skill::novice, intent::Skill::intermediate}) {
    const SyntheticOperatorParams p = SyntheticOperatorParams::for_skill(skill);
    for (int i = 0; i < 300; ++i) {
      ThrowCue c;
      c.hand_start_m = home;
      c.catch_point_m = home + Eigen::Vector3d(0.3 * u(rng), 0.15 + 0.1 * u(rng), 0.3 * u(rng));
      c.go_s = 0.0;
      c.arrival_s = 0.65 + 0.1 * u(rng);
      const intent::SyntheticReach reach = intent::synthesize_reach(p, c, 100.0, c.arrival_s + 0.5, 1000 + i);
      if (reach.wrong_direction) continue;
      RecordedTrial trial;
      trial.trial_id = i;
      trial.system = "A";
      trial.caught = false;
      trial.hand = reach.samples;
      trial.ball = straight_ball(c.catch_point_m, from_front, c.go_s, c.go_s + c.arrival_s);
      const TrialAnalysis a = analyze_trial(trial, AnalysisParams{});
      if (!a.first) {
        ++missing;
        continue;
      }
      const double error_s = a.first->duration_s() - reach.motion[0].duration_s;
      sum_sq += error_s * error_s;
      worst = std::max(worst, std::abs(error_s));
      ++n;
    }
  }
  ASSERT_GE(n, 500);
  EXPECT_EQ(missing, 0);
  EXPECT_LT(std::sqrt(sum_sq / n), 0.035) << n << " reaches";
  EXPECT_LT(worst, 0.25);
}

// A subject who moves only as the ball passes: the window (go − 0.1 s to
// impact + 0.2 s) sees the reach's start, its speed still rising. The fit's
// components last at most 1.5 s, so what is given as the first MJ is no bell
// tens of seconds wide, as the rising edge alone made it.
TEST(IntentAnalysis, AReachBegunAsTheWindowClosesIsNoBellWiderThanTheBound) {
  // Still at its start until 1.9 s, then one 0.5 s reach; the ball passes at 1.8 s.
  intent::MinimumJerkSum motion(cue.hand_start_m);
  ASSERT_TRUE(motion.add({cue.catch_point_m - cue.hand_start_m, 1.9, 0.5}));
  std::mt19937_64 rng(9);
  std::normal_distribution<double> noise(0.0, 0.0003);
  RecordedTrial trial;
  trial.trial_id = 7;
  trial.system = "A";
  trial.caught = false;
  for (int k = 0; k <= 2600; ++k) {
    const double t = 0.001 * k;
    trial.hand.push_back({t, motion.evaluate(t).position_m + Eigen::Vector3d(noise(rng), noise(rng), noise(rng))});
  }
  trial.ball = straight_ball(cue.catch_point_m, from_front, cue.go_s, cue.go_s + cue.arrival_s);
  const TrialAnalysis a = analyze_trial(trial, AnalysisParams{});
  ASSERT_TRUE(a.skipped.empty()) << a.skipped;
  const double window_end = a.speed_times_s.back();
  ASSERT_LT(1.9, window_end - 0.05) << "the window ends at " << window_end << " s";
  ASSERT_GT(2.4, window_end + 0.05) << "the window ends at " << window_end << " s";
  for (const intent::SpeedComponent& k : a.components) EXPECT_LE(k.duration_s(), 1.5 + 1e-12);
  if (a.first) {
    EXPECT_LE(a.first->duration_s(), 1.5 + 1e-12);
  }
}

TEST(IntentAnalysis, HandStoppingShortOfTheBallPathGivesThatRatio) {
  // The ball flies along x through P; the hand starts 35 cm from the path
  // along y and stops 5 cm short of it: R = 0.05 / 0.35.
  const Eigen::Vector3d p(0.35, 0.0, 1.45);
  const Eigen::Vector3d along_x(3.0, 0.0, 0.0);
  ThrowCue c = cue;
  c.hand_start_m = p + Eigen::Vector3d(0.0, 0.35, 0.0);
  c.catch_point_m = p + Eigen::Vector3d(0.0, 0.05, 0.0);
  Made m = make_trial(2, "S1", "A", false, exact_expert(), c, along_x, 5);
  m.trial.ball = straight_ball(p, along_x, c.go_s, c.go_s + c.arrival_s);
  const TrialAnalysis a = analyze_trial(m.trial, AnalysisParams{});
  ASSERT_TRUE(a.skipped.empty()) << a.skipped;
  EXPECT_NEAR(a.initial_distance_m, 0.35, 1e-6);
  EXPECT_NEAR(a.closest_distance_m, 0.05, 1e-4);
  ASSERT_TRUE(a.r.has_value());
  EXPECT_NEAR(*a.r, 0.05 / 0.35, 1e-3);
  EXPECT_NEAR(a.catch_position_m.y(), 0.05, 1e-3);
}

TEST(IntentAnalysis, ExtrapolationErrorsFollowTheMinimumJerkShape) {
  const Made m = make_trial(3, "S1", "A", true, exact_expert(), cue, from_front, 7);
  const double extent = m.reach.motion[0].displacement_m.norm();
  const TrialAnalysis a = analyze_trial(m.trial, AnalysisParams{});
  ASSERT_EQ(a.alpha_errors.size(), 10u);
  // α = 0.5: the hand is halfway (s(½) = ½), so holding it errs by half the extent.
  const AlphaErrors& half = a.alpha_errors[4];
  EXPECT_DOUBLE_EQ(half.alpha, 0.5);
  EXPECT_NEAR(half.to_first_end.zeroth_m, 0.5 * extent, 0.03 * extent);
  // At the end nothing is left to predict; and the MJ model beats holding still from the peak on.
  EXPECT_LT(a.alpha_errors[9].to_first_end.zeroth_m, 0.01 * extent);
  for (std::size_t i = 4; i < 8; ++i) {
    ASSERT_TRUE(a.alpha_errors[i].to_first_end.mj_available) << i;
    EXPECT_LT(a.alpha_errors[i].to_first_end.mj_m, a.alpha_errors[i].to_first_end.zeroth_m) << i;
  }
}

TEST(IntentAnalysis, OneReplayForEveryAlphaGivesWhatEachAlphaAloneGives) {
  SyntheticOperatorParams p = SyntheticOperatorParams::for_skill(intent::Skill::intermediate);
  const Made m = make_trial(8, "S1", "A", true, p, cue, from_front, 17);
  const TrialAnalysis a = analyze_trial(m.trial, AnalysisParams{});
  ASSERT_TRUE(a.first.has_value()) << a.fit_missing;
  ASSERT_EQ(a.alpha_errors.size(), 10u);
  for (const AlphaErrors& e : a.alpha_errors) {
    const intent::ExtrapolationErrors alone = intent::extrapolation_errors(m.trial.hand, *a.first, e.alpha);
    EXPECT_EQ(e.to_first_end.mj_available, alone.mj_available) << e.alpha;
    EXPECT_DOUBLE_EQ(e.to_first_end.mj_m, alone.mj_m) << e.alpha;
    EXPECT_DOUBLE_EQ(e.to_first_end.zeroth_m, alone.zeroth_m) << e.alpha;
    EXPECT_DOUBLE_EQ(e.to_first_end.first_m, alone.first_m) << e.alpha;
    EXPECT_DOUBLE_EQ(e.to_first_end.second_m, alone.second_m) << e.alpha;
  }
}

TEST(IntentAnalysis, PredictionReachesSixCentimetresBeforeTheHandDoes) {
  const Made m = make_trial(4, "S1", "A", true, exact_expert(), cue, from_front, 11);
  const AnalysisParams params;
  const TrialAnalysis a = analyze_trial(m.trial, params);
  ASSERT_TRUE(a.within_predicted_s && a.within_hand_s);
  // The hand is within 6 cm of its end for the last ~28 % of its 30+ cm reach.
  EXPECT_GT(*a.within_hand_s, 0.03);
  const double gain = *a.within_predicted_s - *a.within_hand_s;
  EXPECT_GT(gain, 0.03);
  EXPECT_LT(gain, 0.25);
  EXPECT_FALSE(a.within_radius_throughout);
  // At impact neither is outside; 0.5 s before, the hand still is.
  EXPECT_EQ(a.outside_hand[0], std::optional<bool>(false));
  EXPECT_EQ(a.outside_hand[100], std::optional<bool>(true));
}

TEST(IntentAnalysis, Fig415IsTheMedianDeviationOverTheTrialsOfFig414) {
  const SyntheticOperatorParams p = SyntheticOperatorParams::for_skill(intent::Skill::expert);
  std::vector<RecordedTrial> trials;
  for (int i = 0; i < 5; ++i)
    trials.push_back(make_trial(20 + i, "S1", "B", i % 2 == 0, p, cue, from_front, 300 + static_cast<std::uint64_t>(i)).trial);
  const StudyAnalysis s = analyze_study(trials, AnalysisParams{});
  const std::size_t at_200ms = 40;  // 5 ms steps
  ASSERT_GT(s.fig_4_14.size(), at_200ms);
  ASSERT_EQ(s.fig_4_14[at_200ms].trials, 5u);
  std::vector<double> predicted, hand;
  for (const TrialAnalysis& a : s.trials) {
    ASSERT_TRUE(a.deviation_predicted_m[at_200ms] && a.deviation_hand_m[at_200ms]);
    predicted.push_back(*a.deviation_predicted_m[at_200ms]);
    hand.push_back(*a.deviation_hand_m[at_200ms]);
    // The deviation and Fig. 4.14's outside flag are one measurement.
    EXPECT_EQ(*a.outside_predicted[at_200ms], predicted.back() > 0.06);
    // At impact the hand is the catch position.
    EXPECT_LT(*a.deviation_hand_m[0], 1e-9);
  }
  std::sort(predicted.begin(), predicted.end());
  std::sort(hand.begin(), hand.end());
  EXPECT_DOUBLE_EQ(s.fig_4_14[at_200ms].median_predicted_m, predicted[2]);
  EXPECT_DOUBLE_EQ(s.fig_4_14[at_200ms].median_hand_m, hand[2]);
  // 200 ms before impact these reaches are under way: the prediction is already nearer the end than the hand.
  EXPECT_LT(s.fig_4_14[at_200ms].median_predicted_m, 0.5 * s.fig_4_14[at_200ms].median_hand_m);
  EXPECT_GT(s.fig_4_14[at_200ms].median_hand_m, 0.06);
}

TEST(IntentAnalysis, TooFewSamplesOrNoOutcomeAreSkippedWithTheReason) {
  Made m = make_trial(5, "S1", "A", true, exact_expert(), cue, from_front, 1);
  RecordedTrial few = m.trial;
  few.hand.resize(3);
  TrialAnalysis a = analyze_trial(few, AnalysisParams{});
  EXPECT_EQ(a.skipped, "3 usable operator targets in the trial, at least 10 needed");

  RecordedTrial broken = m.trial;
  for (std::size_t i = 0; i < broken.hand.size(); i += 2) broken.hand[i].position_m.x() = std::nan("");
  a = analyze_trial(broken, AnalysisParams{});
  EXPECT_EQ(a.hand_samples, m.trial.hand.size() / 2);  // the NaN half left out, the rest analysed
  EXPECT_TRUE(a.skipped.empty()) << a.skipped;

  RecordedTrial no_outcome = m.trial;
  no_outcome.caught.reset();
  EXPECT_EQ(analyze_trial(no_outcome, AnalysisParams{}).skipped, "no throw outcome");

  RecordedTrial no_ball = m.trial;
  no_ball.ball.resize(1);
  EXPECT_EQ(analyze_trial(no_ball, AnalysisParams{}).skipped,
            "1 ball estimates in flight for the throw, at least 3 needed");

  RecordedTrial resting = m.trial;
  for (auto& s : resting.hand) s.position_m = cue.hand_start_m;
  a = analyze_trial(resting, AnalysisParams{});
  EXPECT_FALSE(a.first.has_value());
  EXPECT_EQ(a.fit_missing.rfind("no reach to fit", 0), 0u) << a.fit_missing;
}

TEST(IntentAnalysis, StudyTablesCountPerSubjectAndSystem) {
  SyntheticOperatorParams p = SyntheticOperatorParams::for_skill(intent::Skill::expert);
  p.max_corrections = 0;
  std::vector<RecordedTrial> trials;
  std::vector<double> s1_durations;
  const bool caught[6] = {true, true, false, true, false, false};
  for (int i = 0; i < 6; ++i) {
    const std::string subject = i < 3 ? "S1" : "S2";
    const std::string system = i % 2 == 0 ? "A" : "C";
    Made m = make_trial(10 + i, subject, system, caught[i], p, cue, from_front, 100 + static_cast<std::uint64_t>(i));
    trials.push_back(m.trial);
  }
  RecordedTrial unfinished = trials[0];
  unfinished.trial_id = 99;
  unfinished.caught.reset();
  trials.push_back(unfinished);

  const StudyAnalysis s = analyze_study(trials, AnalysisParams{});
  ASSERT_EQ(s.trials.size(), 7u);
  EXPECT_EQ(s.trials[6].skipped, "no throw outcome");
  // Table 4.1: S1, S2, total; its statistics are those of the trials' own first MJs.
  ASSERT_EQ(s.table_4_1.size(), 3u);
  EXPECT_EQ(s.table_4_1[0].subject_code, "S1");
  EXPECT_EQ(s.table_4_1[0].duration_s.n, 3u);
  EXPECT_EQ(s.table_4_1[1].duration_s.n, 3u);
  EXPECT_TRUE(s.table_4_1[2].total);
  EXPECT_EQ(s.table_4_1[2].duration_s.n, 6u);
  std::vector<double> d1;
  for (int i = 0; i < 3; ++i) d1.push_back(s.trials[static_cast<std::size_t>(i)].first->duration_s());
  const Stats expect = stats_of(d1);
  EXPECT_DOUBLE_EQ(s.table_4_1[0].duration_s.mean, expect.mean);
  EXPECT_DOUBLE_EQ(s.table_4_1[0].duration_s.sd, expect.sd);
  EXPECT_EQ(s.table_4_1[0].catches.caught, 2u);
  EXPECT_EQ(s.table_4_1[0].catches.throws, 3u);
  EXPECT_EQ(s.table_4_1[1].catches.caught, 1u);
  // Tables 4.2–4.3: A caught 1 of 3 (trials 0, 2, 4), C 2 of 3 (1, 3, 5); the unfinished one is not a throw.
  ASSERT_EQ(s.catch_by_system.size(), 2u);
  EXPECT_EQ(s.catch_by_system[0].first, "A");
  EXPECT_EQ(s.catch_by_system[0].second.caught, 1u);
  EXPECT_EQ(s.catch_by_system[0].second.throws, 3u);
  EXPECT_EQ(s.catch_by_system[1].second.caught, 2u);
  EXPECT_EQ(s.catch_by_system[1].second.throws, 3u);
  ASSERT_EQ(s.catch_by_subject_system.size(), 4u);
  EXPECT_EQ(s.catch_by_subject_system[0].first, (std::pair<std::string, std::string>{"S1", "A"}));
  EXPECT_EQ(s.catch_by_subject_system[0].second.throws, 2u);  // trials 0 and 2
  EXPECT_EQ(s.catch_by_subject_system[0].second.caught, 1u);
  // K and R per system, with the total last.
  ASSERT_EQ(s.systems.size(), 3u);
  EXPECT_EQ(s.systems[2].r.n, 6u);
  EXPECT_EQ(s.systems[0].r.n + s.systems[1].r.n, 6u);
  // Figs. 4.17 per subject, 4.18 per system and over all.
  ASSERT_EQ(s.fig_4_17.size(), 2u);
  ASSERT_EQ(s.fig_4_18.size(), 3u);
  EXPECT_EQ(s.fig_4_18[2].second[4].trials, 6u);
  EXPECT_EQ(s.time_gains_s.size(), 6u);
}

TEST(IntentAnalysis, ClassificationAgainstOwnAndOtherBallPaths) {
  // Four throws along x whose paths lie 50 cm apart; each hand reaches its own.
  std::vector<RecordedTrial> trials;
  for (int i = 0; i < 4; ++i) {
    ThrowCue c = cue;
    c.catch_point_m = Eigen::Vector3d(0.35, -0.25 + 0.5 * (i % 2), 1.2 + 0.5 * (i / 2));
    c.hand_start_m = Eigen::Vector3d(0.35, 0.0, 1.45);
    Made m = make_trial(20 + i, "S1", "A", true, exact_expert(), c, Eigen::Vector3d(3.0, 0.0, 0.0),
                        static_cast<std::uint64_t>(30 + i));
    trials.push_back(m.trial);
  }
  AnalysisParams params;
  params.threshold_max_m = 0.60;
  const StudyAnalysis s = analyze_study(trials, params);
  ASSERT_EQ(s.fig_4_16.size(), 4u);
  const ClassificationCurve& at_impact = s.fig_4_16[0];
  EXPECT_DOUBLE_EQ(at_impact.before_impact_s, 0.0);
  ASSERT_EQ(at_impact.cells.size(), 60u);
  const ClassificationCell& ten = at_impact.cells[9];
  EXPECT_NEAR(ten.threshold_m, 0.10, 1e-12);
  EXPECT_EQ(ten.own, 4u);
  EXPECT_EQ(ten.other_pairs, 12u);
  EXPECT_EQ(ten.false_negatives, 0u);  // at impact the hand is on its own path
  EXPECT_EQ(ten.false_positives, 0u);  // and 50 cm from the nearest other
  // Past 50 cm the two neighbouring paths of each count (8 of 12 pairs), not the diagonal one (71 cm).
  EXPECT_EQ(at_impact.cells[48].false_positives, 0u);
  EXPECT_EQ(at_impact.cells[51].false_positives, 8u);
  EXPECT_EQ(at_impact.cells[59].false_positives, 8u);
  const ClassificationCurve& at_200 = s.fig_4_16[2];
  EXPECT_DOUBLE_EQ(at_200.before_impact_s, 0.2);
  EXPECT_EQ(at_200.cells[29].false_negatives, 0u);  // the prediction then is within 30 cm of its own path
  // False positives only grow with the threshold, false negatives only shrink.
  for (const ClassificationCurve& c : s.fig_4_16) {
    for (std::size_t k = 1; k < c.cells.size(); ++k) {
      EXPECT_GE(c.cells[k].false_positives, c.cells[k - 1].false_positives);
      EXPECT_LE(c.cells[k].false_negatives, c.cells[k - 1].false_negatives);
    }
  }
}

// The distance from a point to a polyline, measured on every segment.
double brute_distance(const std::vector<intent::TimedPoint>& path, const Eigen::Vector3d& p) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 1; i < path.size(); ++i) {
    const Eigen::Vector3d a = path[i - 1].position_m;
    const Eigen::Vector3d d = path[i].position_m - a;
    const double f = std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0);
    best = std::min(best, (p - a - f * d).norm());
  }
  return best;
}

TEST(IntentAnalysis, ClassificationCountsEveryPairAsMeasuringEachWould) {
  // Twelve throws through points spread over a 60 × 60 cm window, from 3 m away and sideways, so that some
  // pairs are within the thresholds and most are not.
  std::vector<RecordedTrial> trials;
  for (int i = 0; i < 12; ++i) {
    ThrowCue c = cue;
    c.catch_point_m = Eigen::Vector3d(0.35, -0.30 + 0.055 * i, 1.0 + 0.6 * ((i * 5) % 12) / 11.0);
    const Eigen::Vector3d from(3.0, 0.4 * ((i % 3) - 1), 0.3);
    trials.push_back(make_trial(40 + i, "S1", "A", true, SyntheticOperatorParams::for_skill(intent::Skill::intermediate),
                                c, from, static_cast<std::uint64_t>(70 + i)).trial);
  }
  const AnalysisParams params;
  const StudyAnalysis s = analyze_study(trials, params);
  std::size_t some_within = 0;
  for (std::size_t c = 0; c < s.fig_4_16.size(); ++c) {
    std::vector<double> own, other;
    for (std::size_t i = 0; i < trials.size(); ++i) {
      const auto& e = s.trials[i].endpoint_before_impact[c];
      if (!e) continue;
      for (std::size_t j = 0; j < trials.size(); ++j) (i == j ? own : other).push_back(brute_distance(trials[j].ball, *e));
    }
    for (const ClassificationCell& cell : s.fig_4_16[c].cells) {
      std::size_t fp = 0, fn = 0;
      for (const double d : other) fp += d <= cell.threshold_m ? 1 : 0;
      for (const double d : own) fn += d > cell.threshold_m ? 1 : 0;
      EXPECT_EQ(cell.false_positives, fp) << c << " " << cell.threshold_m;
      EXPECT_EQ(cell.false_negatives, fn) << c << " " << cell.threshold_m;
      EXPECT_EQ(cell.other_pairs, other.size());
      some_within += fp;
    }
  }
  EXPECT_GT(some_within, 0u);
}

TEST(IntentAnalysis, StatsAndQuantiles) {
  const Stats s = stats_of({1.0, 2.0, 3.0, 4.0});
  EXPECT_EQ(s.n, 4u);
  EXPECT_DOUBLE_EQ(s.mean, 2.5);
  EXPECT_NEAR(s.sd, std::sqrt(5.0 / 3.0), 1e-12);
  EXPECT_EQ(stats_of({}).n, 0u);
  EXPECT_DOUBLE_EQ(stats_of({7.0}).sd, 0.0);
  EXPECT_DOUBLE_EQ(quantile({3.0, 1.0, 2.0}, 0.5), 2.0);
  EXPECT_DOUBLE_EQ(quantile({0.0, 10.0}, 0.15), 1.5);
}

}  // namespace
}  // namespace leadtime::server::experiments
