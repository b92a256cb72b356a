#include "tests/subject/subject_model.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "shared/core/error.hpp"

namespace leadtime::intent {
namespace {

const Eigen::Vector3d home_base(0.20, 0.0, 1.30);
const Eigen::Vector3d home_rim(0.45, 0.0, 1.30);
const Eigen::Vector3d gravity(0.0, 0.0, -9.81);

// A drag-free ball launched at launch_s from the launcher's mouth to pass
// `through` flight_s later, and the console showing it every 20 ms with its
// trajectory sampled every 10 ms for 1.5 s ahead.
struct ShownThrow {
  std::uint32_t number = 1;
  double launch_s = 1.0;
  double flight_s = 0.8;
  Eigen::Vector3d mouth = Eigen::Vector3d(4.65, 0.0, 1.15);
  Eigen::Vector3d through = home_rim + Eigen::Vector3d(0.0, 0.10, 0.05);

  [[nodiscard]] Eigen::Vector3d velocity() const { return (through - mouth) / flight_s - 0.5 * gravity * flight_s; }
  [[nodiscard]] Eigen::Vector3d at(double t) const {
    const double s = t - launch_s;
    return mouth + velocity() * s + 0.5 * gravity * s * s;
  }
};

struct Console {
  std::vector<ViewTrajectoryPoint> samples;
  std::optional<std::uint32_t> last_throw;

  ConsoleView show(const ShownThrow& b, double t) {
    ConsoleView v;
    v.time_s = t;
    v.last_throw = last_throw;
    samples.clear();
    const bool flying = t >= b.launch_s && t <= b.launch_s + b.flight_s + 0.3;
    if (t < b.launch_s) {
      v.ball = ViewBall{b.mouth, false, b.number - 1};
    } else if (flying) {
      v.ball = ViewBall{b.at(t), true, b.number};
      for (int k = 0; k < 150; ++k) samples.push_back({0.01 * k, b.at(t + 0.01 * k)});
    }
    v.trajectory = samples;
    return v;
  }
};

struct Sent {
  double t_s;
  SubjectTarget target;
};

SubjectParams params(Skill skill, std::uint64_t seed) {
  SubjectParams p;
  p.skill = skill;
  p.seed = seed;
  p.home_base_m = home_base;
  p.home_rim_m = home_rim;
  return p;
}

// Views every 20 ms and targets every 10 ms from t = 0 to `until_s`.
std::vector<Sent> run(SubjectModel& m, const ShownThrow& b, double until_s, Console& console) {
  std::vector<Sent> out;
  for (int k = 0; k * 0.01 <= until_s; ++k) {
    const double t = 0.01 * k;
    if (k % 2 == 0) m.observe(console.show(b, t));
    out.push_back({t, m.target_at(t)});
  }
  return out;
}

std::vector<Sent> run(SubjectModel& m, const ShownThrow& b, double until_s = 4.0) {
  Console console;
  return run(m, b, until_s, console);
}

// The point of the ball's path nearest the rim at home, by a 0.1 ms scan.
Eigen::Vector3d nearest_on_path(const ShownThrow& b) {
  Eigen::Vector3d best = b.at(b.launch_s);
  for (double t = b.launch_s; t < b.launch_s + 1.5; t += 1e-4) {
    if ((b.at(t) - home_rim).norm() < (best - home_rim).norm()) best = b.at(t);
  }
  return best;
}

TEST(SubjectModel, GoIsTheFirstViewOfTheBallFlyingAndTheHandStaysHomeUntilItsReaction) {
  for (const Skill skill : {Skill::novice, Skill::intermediate, Skill::expert}) {
    SubjectModel m(params(skill, 11));
    const ShownThrow b;
    const std::vector<Sent> sent = run(m, b);
    ASSERT_TRUE(m.current_throw());
    const SubjectThrow& t = *m.current_throw();
    EXPECT_EQ(t.throw_number, 1u);
    EXPECT_NEAR(t.go_s, b.launch_s, 1e-9);  // the view at 1.00 s is the first in flight
    // The hand holds the device from the first sample on (every 10 ms, none missed): at home,
    // within its tremor and the sensor's noise, until go + the drawn reaction; the reach starts then.
    ASSERT_EQ(sent.size(), 401u);
    EXPECT_EQ(sent.front().t_s, 0.0);
    EXPECT_GE(t.reaction_s, m.operator_params().min_reaction_s);
    EXPECT_GE(t.reach_start_s, t.go_s + t.reaction_s - 1e-9);
    const auto first_reaching =
        std::find_if(sent.begin(), sent.end(), [](const Sent& s) { return s.target.phase == SubjectPhase::reaching; });
    ASSERT_NE(first_reaching, sent.end());
    EXPECT_GE(first_reaching->t_s, t.go_s + t.reaction_s - 1e-9);
    EXPECT_LT(first_reaching->t_s, t.go_s + t.reaction_s + 0.01 + 1e-9);
    double worst_before_m = 0.0;
    for (auto s = sent.begin(); s != first_reaching; ++s) {
      EXPECT_TRUE(s->target.phase == SubjectPhase::waiting || s->target.phase == SubjectPhase::reacting);
      EXPECT_EQ(s->target.phase == SubjectPhase::reacting, s->t_s >= t.go_s - 1e-9) << s->t_s;
      worst_before_m = std::max(worst_before_m, (s->target.base_m - home_base).norm());
    }
    EXPECT_LT(worst_before_m, 0.005);
    for (const Sent& s : sent) {
      if ((s.target.base_m - home_base).norm() > 0.01) {
        EXPECT_GE(s.t_s, t.go_s + m.operator_params().min_reaction_s);
        break;
      }
    }
  }
}

TEST(SubjectModel, PerceivesTheTrajectorysPointNearestTheCanAndReachesThere) {
  const ShownThrow b;
  const Eigen::Vector3d nearest = nearest_on_path(b);
  double worst_end_m = 0.0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    SubjectModel m(params(Skill::expert, seed));
    const std::vector<Sent> sent = run(m, b);
    const SubjectThrow& t = *m.current_throw();
    // The 10 ms samples put the nearest within half a sample (≤ 3.5 cm at 7 m/s) of the true nearest point.
    EXPECT_LT((t.catch_point_m - nearest).norm(), 0.035);
    // Arrival: when the path is nearest, 0.8 s after the launch within a sample.
    EXPECT_NEAR(t.arrival_s, b.launch_s + b.flight_s, 0.02);
    // At arrival an expert's can base is near the point (perception σ 2 cm per axis, corrected).
    for (const Sent& s : sent) {
      if (std::abs(s.t_s - t.arrival_s) < 0.005) {
        worst_end_m = std::max(worst_end_m, (s.target.base_m - (nearest + home_base - home_rim)).norm());
      }
    }
  }
  EXPECT_LT(worst_end_m, 0.10);
}

TEST(SubjectModel, AFarBallIsReachedForOnlyAsFarAsTheSubjectReaches) {
  ShownThrow b;
  b.through = home_rim + Eigen::Vector3d(0.0, 1.5, 0.0);
  SubjectParams p = params(Skill::expert, 3);
  p.reach_m = 0.5;
  SubjectModel m(p);
  (void)run(m, b);
  ASSERT_TRUE(m.current_throw());
  EXPECT_NEAR((m.current_throw()->catch_point_m - home_rim).norm(), 0.5, 1e-9);
}

TEST(SubjectModel, AfterTheBallHasPassedTheHandGoesHomeAndWaitsThere) {
  const ShownThrow b;
  SubjectModel m(params(Skill::intermediate, 5));
  const std::vector<Sent> sent = run(m, b);
  const SubjectThrow& t = *m.current_throw();
  const SubjectParams& p = m.params();
  ASSERT_FALSE(sent.empty());
  // Reaching until arrival + hold, returning for return_s, home for home_hold_s; then the throw is
  // done and the hand waits at home for the next one, still on the device.
  const auto last_holding = std::find_if(sent.rbegin(), sent.rend(),
                                         [](const Sent& s) { return s.target.phase == SubjectPhase::holding_home; });
  ASSERT_NE(last_holding, sent.rend());
  EXPECT_EQ(last_holding->target.base_m, home_base);
  EXPECT_NEAR(last_holding->t_s, t.arrival_s + p.pass_hold_s + p.return_s + p.home_hold_s, 0.02);
  int waiting_after = 0;
  for (auto s = sent.rbegin(); s != last_holding; ++s) {
    EXPECT_EQ(s->target.phase, SubjectPhase::waiting);
    EXPECT_EQ(s->target.base_m, home_base);
    EXPECT_EQ(s->target.throw_number, 1u);
    ++waiting_after;
  }
  EXPECT_NEAR(waiting_after, (4.0 - last_holding->t_s) * 100.0, 1.0);
  int reaching = 0, returning = 0, holding = 0;
  for (const Sent& s : sent) {
    reaching += s.target.phase == SubjectPhase::reaching;
    returning += s.target.phase == SubjectPhase::returning;
    holding += s.target.phase == SubjectPhase::holding_home;
    if (s.target.phase == SubjectPhase::reaching) {
      EXPECT_LE(s.t_s, t.arrival_s + p.pass_hold_s + 1e-9);
    }
  }
  EXPECT_NEAR(returning, p.return_s * 100.0, 1.0);
  EXPECT_NEAR(holding, p.home_hold_s * 100.0, 1.0);
  EXPECT_GT(reaching, 30);
  // Consecutive targets on the way home move at most a return's peak speed allows (no jump).
  double worst_step_m = 0.0;
  for (std::size_t i = 1; i < sent.size(); ++i) {
    if (sent[i].target.phase == SubjectPhase::returning && sent[i - 1].target.phase == SubjectPhase::returning)
      worst_step_m = std::max(worst_step_m, (sent[i].target.base_m - sent[i - 1].target.base_m).norm());
  }
  EXPECT_LT(worst_step_m, 1.875 * 0.7 / p.return_s * 0.01 + 1e-3);
  EXPECT_EQ(m.phase(), SubjectPhase::waiting);
  EXPECT_EQ(m.throws_finished(), 1u);
}

TEST(SubjectModel, TheNextThrowIsCaughtForAgainAndAnOldOneIsNot) {
  SubjectModel m(params(Skill::expert, 9));
  Console console;
  ShownThrow first;
  (void)run(m, first, 4.0, console);
  ASSERT_EQ(m.throws_finished(), 1u);
  // The same throw shown again (a replayed frame): ignored.
  const double t0 = 4.0;
  first.launch_s = t0 + 0.5;
  for (int k = 0; k < 100; ++k) m.observe(console.show(first, t0 + 0.02 * k));
  EXPECT_EQ(m.phase(), SubjectPhase::waiting);
  ShownThrow second;
  second.number = 2;
  second.launch_s = 6.5;
  std::vector<Sent> sent;
  for (int k = 0; k < 400; ++k) {
    const double t = 6.0 + 0.01 * k;
    if (k % 2 == 0) m.observe(console.show(second, t));
    sent.push_back({t, m.target_at(t)});
  }
  // Waiting at home after the first throw, then the second's.
  ASSERT_FALSE(sent.empty());
  EXPECT_EQ(sent.front().target.throw_number, 1u);
  EXPECT_EQ(sent.front().target.phase, SubjectPhase::waiting);
  const auto first_reaching =
      std::find_if(sent.begin(), sent.end(), [](const Sent& s) { return s.target.phase == SubjectPhase::reaching; });
  ASSERT_NE(first_reaching, sent.end());
  EXPECT_EQ(first_reaching->target.throw_number, 2u);
  EXPECT_NEAR(m.current_throw()->go_s, 6.5, 0.02 + 1e-9);
  EXPECT_EQ(m.throws_finished(), 2u);
}

TEST(SubjectModel, AThrowLaunchedWhileTheHandWaitsAtHomeIsCaughtFromItsGo) {
  SubjectModel m(params(Skill::expert, 9));
  Console console;
  const ShownThrow first;
  // Until the hand is home and holding there.
  std::vector<Sent> sent;
  double t = 0.0;
  for (int k = 0; m.phase() != SubjectPhase::holding_home && k < 1000; ++k) {
    t = 0.01 * k;
    if (k % 2 == 0) m.observe(console.show(first, t));
    sent.push_back({t, m.target_at(t)});
  }
  ASSERT_EQ(m.phase(), SubjectPhase::holding_home);
  // The next throw launches now, while the hand holds home (the study's arm is home, so it may).
  ShownThrow second;
  second.number = 2;
  second.launch_s = t + 0.05;
  for (int k = 1; k < 150; ++k) {
    const double now = t + 0.01 * k;
    if (k % 2 == 0) m.observe(console.show(second, now));
    sent.push_back({now, m.target_at(now)});
  }
  ASSERT_TRUE(m.current_throw().has_value());
  EXPECT_EQ(m.current_throw()->throw_number, 2u);
  EXPECT_NEAR(m.current_throw()->go_s, second.launch_s, 0.02 + 1e-9);  // seen at once, not after the hold
  EXPECT_EQ(m.throws_finished(), 1u);
  int reaching_second = 0;
  for (const Sent& s : sent) reaching_second += s.target.throw_number == 2u && s.target.phase == SubjectPhase::reaching;
  EXPECT_GT(reaching_second, 30);
}

TEST(SubjectModel, AnUninformedSubjectGrowsUnsureAfterItsCanMovesOnItsOwn) {
  for (const bool informed : {false, true}) {
    SubjectParams p = params(Skill::expert, 9);
    p.informed = informed;
    SubjectModel m(p);
    Console console;
    for (std::uint32_t n = 1; n <= 5; ++n) {
      ShownThrow b;
      b.number = n;
      b.launch_s = 1.0 + 4.0 * (n - 1);
      for (int k = 0; k < 400; ++k) {
        const double t = b.launch_s - 1.0 + 0.01 * k;
        ConsoleView v = console.show(b, t);
        v.arm_autonomous = t > b.launch_s + 0.5 && t < b.launch_s + 0.8;  // the can moves on its own
        if (k % 2 == 0) m.observe(v);
        (void)m.target_at(t);
      }
    }
    EXPECT_EQ(m.throws_finished(), 5u);
    // At most confusion_throws (3) of them count; an informed subject expects the takeover.
    EXPECT_EQ(m.surprises(), informed ? 0 : 3) << informed;
  }
}

TEST(SubjectModel, OutcomeInEndsTheReach) {
  const ShownThrow b;
  SubjectModel m(params(Skill::expert, 2));
  Console console;
  std::vector<Sent> sent;
  for (int k = 0; k <= 400; ++k) {
    const double t = 0.01 * k;
    if (t >= 1.5) console.last_throw = 1;  // caught early (as if the can met the ball)
    if (k % 2 == 0) m.observe(console.show(b, t));
    sent.push_back({t, m.target_at(t)});
  }
  double last_reach_s = 0.0;
  for (const Sent& s : sent)
    if (s.target.phase == SubjectPhase::reaching) last_reach_s = s.t_s;
  EXPECT_LT(last_reach_s, 1.5 + 0.02 + 1e-9);
}

TEST(SubjectModel, ANewerTrajectoryReaimsTheHand) {
  // The first trajectories say the ball comes 15 cm lower than it does (an early,
  // uncertain estimate); from 0.3 s into the flight the console shows the true path.
  const ShownThrow shown_throw;
  ShownThrow early = shown_throw;
  early.through = shown_throw.through - Eigen::Vector3d(0.0, 0.0, 0.15);
  SubjectModel m(params(Skill::expert, 4));
  Console console;
  std::vector<Sent> sent;
  for (int k = 0; k <= 400; ++k) {
    const double t = 0.01 * k;
    const ShownThrow& shown = t < shown_throw.launch_s + 0.3 ? early : shown_throw;
    if (k % 2 == 0) {
      ConsoleView v = console.show(shown, t);
      if (v.ball && v.ball->in_flight) v.ball->position_m = shown_throw.at(t);
      m.observe(v);
    }
    sent.push_back({t, m.target_at(t)});
  }
  const SubjectThrow& t = *m.current_throw();
  EXPECT_GE(t.reaims, 1u);
  // Planned afresh before it started: the hand leaves home only at the reach's start.
  for (const Sent& s : sent) {
    if (s.t_s < t.reach_start_s) {
      EXPECT_LT((s.target.base_m - home_base).norm(), 0.005) << "at " << s.t_s << " s";
    }
  }
  const Eigen::Vector3d aim = nearest_on_path(shown_throw) + home_base - home_rim;
  EXPECT_LT((t.aimed_base_m - aim).norm(), 0.035);
  // The hand at arrival is nearer the true point than the early one would have had it.
  for (const Sent& s : sent) {
    if (std::abs(s.t_s - t.arrival_s) < 0.005) {
      EXPECT_LT((s.target.base_m - aim).norm(), 0.08);
    }
  }
}

// Thesis §4.7: an informed subject leaves the catch to system C once the console shows the arm assisted.
TEST(SubjectModel, AnInformedSubjectMakesNoCorrectionWhileTheArmIsAssisted) {
  const ShownThrow first;
  ShownThrow later = first;
  later.through = first.through + Eigen::Vector3d(0.0, 0.12, 0.0);
  const auto reaims = [&](bool informed, bool assisted) {
    SubjectParams p = params(Skill::expert, 8);
    p.informed = informed;
    SubjectModel m(p);
    Console console;
    for (int k = 0; k <= 400; ++k) {
      const double t = 0.01 * k;
      if (k % 2 == 0) {
        ConsoleView v = console.show(t < first.launch_s + 0.6 ? first : later, t);
        v.assisted = assisted && t >= first.launch_s + 0.5;
        m.observe(v);
      }
      (void)m.target_at(t);
    }
    return m.current_throw()->reaims;
  };
  EXPECT_EQ(reaims(true, true), 0u);
  EXPECT_EQ(reaims(false, true), 1u);  // uninformed: the colour means nothing to it
  EXPECT_EQ(reaims(true, false), 1u);  // informed, but C has not taken the arm
}

TEST(SubjectModel, TheHandModelCanBeGivenInsteadOfTheSkillDefaults) {
  SubjectParams p = params(Skill::novice, 3);
  SyntheticOperatorParams hand = SyntheticOperatorParams::for_skill(Skill::expert);
  hand.reaction_mean_s = 0.15;
  p.hand = hand;
  const SubjectModel m(p);
  // The arm's lead is added to the given timing as to the skill's.
  EXPECT_DOUBLE_EQ(m.operator_params().reaction_mean_s, 0.15);
  EXPECT_DOUBLE_EQ(m.operator_params().perception_sigma_m, hand.perception_sigma_m);
  p.hand->reaction_sigma_s = -1.0;
  EXPECT_THROW(SubjectModel{p}, Error);
}

TEST(SubjectModel, OnceMovingItReaimsWithASubMovementAndNoJump) {
  // The trajectory shown moves the ball's path 12 cm sideways 0.6 s into the flight, when the reach is under way.
  const ShownThrow first;
  ShownThrow later = first;
  later.through = first.through + Eigen::Vector3d(0.0, 0.12, 0.0);
  SubjectModel m(params(Skill::expert, 8));
  Console console;
  std::vector<Sent> sent;
  for (int k = 0; k <= 400; ++k) {
    const double t = 0.01 * k;
    if (k % 2 == 0) m.observe(console.show(t < first.launch_s + 0.6 ? first : later, t));
    sent.push_back({t, m.target_at(t)});
  }
  const SubjectThrow& t = *m.current_throw();
  ASSERT_LT(t.reach_start_s, first.launch_s + 0.6) << "the reach was under way";
  EXPECT_EQ(t.reaims, 1u);
  EXPECT_LT((t.aimed_base_m - (nearest_on_path(later) + home_base - home_rim)).norm(), 0.035);
  // Consecutive targets 10 ms apart never jump more than a fast hand moves (3 m/s).
  double worst_m = 0.0;
  for (std::size_t i = 1; i < sent.size(); ++i)
    worst_m = std::max(worst_m, (sent[i].target.base_m - sent[i - 1].target.base_m).norm());
  EXPECT_LT(worst_m, 0.03);
}

TEST(SubjectModel, SameSeedSameTargetsAnotherSeedOthers) {
  const ShownThrow b;
  SubjectModel a(params(Skill::novice, 42)), again(params(Skill::novice, 42)), other(params(Skill::novice, 43));
  const std::vector<Sent> x = run(a, b), y = run(again, b), z = run(other, b);
  ASSERT_EQ(x.size(), y.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    EXPECT_EQ(x[i].t_s, y[i].t_s);
    EXPECT_EQ(x[i].target.base_m, y[i].target.base_m);
  }
  double differs_m = 0.0;
  for (std::size_t i = 0; i < std::min(x.size(), z.size()); ++i)
    differs_m = std::max(differs_m, (x[i].target.base_m - z[i].target.base_m).norm());
  EXPECT_GT(differs_m, 0.005);
}

TEST(SubjectModel, NovicesReactLaterAndGoTheWrongWayMoreThanExperts) {
  const ShownThrow b;
  double novice_s = 0.0, expert_s = 0.0;
  int novice_wrong = 0, expert_wrong = 0;
  for (std::uint64_t seed = 1; seed <= 100; ++seed) {
    SubjectModel n(params(Skill::novice, seed)), e(params(Skill::expert, seed));
    (void)run(n, b, 2.2);
    (void)run(e, b, 2.2);
    novice_s += n.current_throw()->reaction_s;
    expert_s += e.current_throw()->reaction_s;
    novice_wrong += n.current_throw()->wrong_direction;
    expert_wrong += e.current_throw()->wrong_direction;
  }
  EXPECT_GT(novice_s / 100.0, expert_s / 100.0 + 0.08);  // 0.32 s against 0.20 s means
  EXPECT_GE(novice_wrong, 5);                            // p = 0.15
  EXPECT_EQ(expert_wrong, 0);
}

TEST(SubjectModel, BadViewsAreIgnored) {
  const ShownThrow b;
  SubjectModel m(params(Skill::expert, 1));
  Console console;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  // A flying ball at a NaN position, a trajectory with a NaN time, a NaN view time: no go.
  ConsoleView v = console.show(b, 1.0);
  v.ball->position_m.x() = nan;
  m.observe(v);
  v = console.show(b, 1.02);
  std::vector<ViewTrajectoryPoint> bad(v.trajectory.begin(), v.trajectory.end());
  bad[3].t_s = nan;
  v.trajectory = bad;
  m.observe(v);
  v = console.show(b, 1.04);
  v.time_s = nan;
  m.observe(v);
  EXPECT_EQ(m.phase(), SubjectPhase::waiting);
  const SubjectTarget waiting = m.target_at(1.5);
  EXPECT_EQ(waiting.phase, SubjectPhase::waiting);
  EXPECT_EQ(waiting.base_m, home_base);
  // The first good view is the go; one older than it afterwards changes nothing.
  m.observe(console.show(b, 1.06));
  EXPECT_EQ(m.phase(), SubjectPhase::reacting);
  EXPECT_NEAR(m.current_throw()->go_s, 1.06, 1e-12);
  m.observe(console.show(b, 1.0));
  EXPECT_NEAR(m.current_throw()->go_s, 1.06, 1e-12);
}

TEST(SubjectModel, BadParamsNameTheirField) {
  SubjectParams p = params(Skill::expert, 1);
  p.rate_hz = 2000.0;
  EXPECT_THROW({ SubjectModel m(p); }, Error);
  try {
    SubjectModel m(p);
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("rate_hz"), std::string::npos) << e.what();
  }
  p = params(Skill::expert, 1);
  p.home_rim_m.x() = std::numeric_limits<double>::infinity();
  EXPECT_THROW({ SubjectModel m(p); }, Error);
}

}  // namespace
}  // namespace leadtime::intent
