#include "tests/subject/synthetic_operator.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "shared/core/error.hpp"

namespace leadtime::intent {
namespace {

const ThrowCue cue{Eigen::Vector3d(0.15, -0.1, 1.35), Eigen::Vector3d(0.45, 0.12, 1.5), 2.0, 0.75};

TEST(SyntheticOperator, FirstReachIsAnMjAfterTheConfiguredReactionTime) {
  SyntheticOperatorParams p = SyntheticOperatorParams::for_skill(Skill::expert);
  p.reaction_mean_s = 0.25;
  p.reaction_sigma_s = 0.0;
  p.end_before_arrival_mean_s = 0.5;  // in a hurry: the reaction time decides the start
  p.end_before_arrival_sigma_s = 0.0;
  p.max_corrections = 0;
  p.tremor_amplitude_m = 0.0;
  p.sensor_noise_m = 0.0;
  const SyntheticReach r = synthesize_reach(p, cue, 1000.0, 1.5, 7);
  ASSERT_EQ(r.motion.size(), 1u);
  EXPECT_DOUBLE_EQ(r.reaction_s, 0.25);
  EXPECT_NEAR(r.start_s, cue.go_s + 0.25, 1e-12);
  const MinimumJerk first{cue.hand_start_m, r.perceived_point_m, r.motion[0].start_s, r.motion[0].duration_s};
  // Every sample is eq. 4.3.
  double worst = 0.0;
  for (const HandSample& s : r.samples)
    worst = std::max(worst, (s.position_m - evaluate(first, s.time_s).position_m).norm());
  EXPECT_LT(worst, 1e-12);
  // The hand has not moved before go + reaction, and has after.
  for (const HandSample& s : r.samples) {
    if (s.time_s <= cue.go_s + 0.25) {
      EXPECT_LT((s.position_m - cue.hand_start_m).norm(), 1e-12);
    } else if (s.time_s >= cue.go_s + 0.27) {
      EXPECT_GT((s.position_m - cue.hand_start_m).norm(), 1e-5);
    }
  }
  // Duration: base + per metre × distance.
  EXPECT_NEAR(r.motion[0].duration_s, p.duration_base_s + p.duration_per_m_s * first.distance_m(),
              3.0 * p.duration_sigma_fraction * r.motion[0].duration_s);
  EXPECT_EQ(r.samples.size(), 1501u);
  EXPECT_DOUBLE_EQ(r.samples.front().time_s, cue.go_s);
}

TEST(SyntheticOperator, ExpertTimesTheReachToEndNearArrival) {
  const SyntheticOperatorParams p = SyntheticOperatorParams::for_skill(Skill::expert);
  double sum_s = 0.0;
  for (int seed = 1; seed <= 100; ++seed) {
    const SyntheticReach r = synthesize_reach(p, cue, 100.0, 1.2, static_cast<std::uint64_t>(seed));
    EXPECT_GE(r.start_s - cue.go_s, r.reaction_s - 1e-12);
    sum_s += cue.go_s + cue.arrival_s - (r.motion[0].start_s + r.motion[0].duration_s);
  }
  EXPECT_NEAR(sum_s / 100.0, p.end_before_arrival_mean_s, 0.015);
}

TEST(SyntheticOperator, CorrectionsAreAtLeast100msApartAndHeadForTheTruePoint) {
  const SyntheticOperatorParams p = SyntheticOperatorParams::for_skill(Skill::novice);
  std::size_t corrected = 0, wrong_way = 0;
  double closer = 0.0;
  for (int seed = 1; seed <= 200; ++seed) {
    const SyntheticReach r = synthesize_reach(p, cue, 100.0, 1.5, static_cast<std::uint64_t>(seed));
    for (std::size_t i = 1; i < r.motion.size(); ++i)
      EXPECT_GE(r.motion[i].start_s - r.motion[i - 1].start_s, 0.1 - 1e-12);
    EXPECT_LE(r.motion.size(), 1 + p.max_corrections);
    if (r.motion.size() > 1) {
      ++corrected;
      closer += (r.perceived_point_m - cue.catch_point_m).norm() - (r.motion.goal_m() - cue.catch_point_m).norm();
    }
    if (r.wrong_direction) ++wrong_way;
  }
  EXPECT_GT(corrected, 100u);           // novices err by 2.8 cm per axis: most correct
  EXPECT_GT(closer / corrected, 0.05);  // and the corrections bring them closer
  EXPECT_GT(wrong_way, 10u);            // 15 % start the wrong way
  EXPECT_LT(wrong_way, 50u);
}

TEST(SyntheticOperator, ExpertHasOneDominantComponent) {
  const SyntheticOperatorParams p = SyntheticOperatorParams::for_skill(Skill::expert);
  for (int seed = 1; seed <= 50; ++seed) {
    const SyntheticReach r = synthesize_reach(p, cue, 100.0, 1.2, static_cast<std::uint64_t>(seed));
    const double first = r.motion[0].displacement_m.norm();
    for (std::size_t i = 1; i < r.motion.size(); ++i) EXPECT_LT(r.motion[i].displacement_m.norm(), 0.5 * first);
    EXPECT_FALSE(r.wrong_direction);
  }
}

TEST(SyntheticOperator, SameSeedSameReachOtherSeedOtherReach) {
  const SyntheticOperatorParams p = SyntheticOperatorParams::for_skill(Skill::intermediate);
  const SyntheticReach a = synthesize_reach(p, cue, 90.0, 1.0, 42);
  const SyntheticReach b = synthesize_reach(p, cue, 90.0, 1.0, 42);
  const SyntheticReach c = synthesize_reach(p, cue, 90.0, 1.0, 43);
  ASSERT_EQ(a.samples.size(), b.samples.size());
  for (std::size_t i = 0; i < a.samples.size(); ++i) {
    EXPECT_EQ(a.samples[i].time_s, b.samples[i].time_s);
    EXPECT_EQ(a.samples[i].position_m, b.samples[i].position_m);
  }
  EXPECT_GT((a.samples.back().position_m - c.samples.back().position_m).norm(), 1e-4);
}

TEST(SyntheticOperator, TremorAndNoiseAreSmall) {
  SyntheticOperatorParams p = SyntheticOperatorParams::for_skill(Skill::expert);
  p.max_corrections = 0;
  const SyntheticReach r = synthesize_reach(p, cue, 1000.0, 1.2, 5);
  double worst = 0.0;
  for (const HandSample& s : r.samples)
    worst = std::max(worst, (s.position_m - r.motion.evaluate(s.time_s).position_m).norm());
  EXPECT_GT(worst, 1e-4);
  EXPECT_LT(worst, std::sqrt(3.0) * p.tremor_amplitude_m + 5.0 * std::sqrt(3.0) * p.sensor_noise_m);
}

TEST(SyntheticOperator, InvalidParamsNameTheField) {
  SyntheticOperatorParams p;
  p.correction_spacing_min_s = 0.05;
  try {
    (void)synthesize_reach(p, cue, 1000.0, 1.0, 1);
    FAIL() << "accepted corrections 50 ms apart";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("correction_spacing_min_s"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)synthesize_reach({}, cue, 0.0, 1.0, 1), Error);
}

}  // namespace
}  // namespace leadtime::intent
