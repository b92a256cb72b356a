#include "server/session/assistance.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <vector>
#include <cmath>
#include <optional>
#include <random>

#include "server/intent/minimum_jerk.hpp"
#include "shared/core/error.hpp"

namespace leadtime::server {
namespace {

using std::chrono::nanoseconds;

nanoseconds at(double s) { return nanoseconds(static_cast<std::int64_t>(std::llround(s * 1e9))); }

const Eigen::Vector3d home(0.57, -0.10, 1.40);
const Eigen::Vector3d goal(0.57, 0.15, 1.55);
// One clean reach from home to the goal, 0.2–0.6 s.
const intent::MinimumJerk reach{home, goal, 0.2, 0.4};

// A ball without gravity or drag: a straight path at 5 m/s along −x, through
// the goal shifted by `offset`, at 1.05 s.
models::BallEstimate ball_at(double t_s, const Eigen::Vector3d& offset) {
  models::BallEstimate e;
  e.state.velocity_mps = Eigen::Vector3d(-5.0, 0.0, 0.0);
  e.state.position_m = goal + offset - e.state.velocity_mps * (1.05 - t_s);
  e.covariance = models::BallCovariance::Identity() * 1e-6;
  e.time = at(t_s);
  e.valid = true;
  return e;
}

models::BallFilterParams straight_ball() {
  models::BallFilterParams p;
  p.ballistics.gravity_mps2 = Eigen::Vector3d::Zero();
  p.ballistics.drag_per_m = 0.0;
  return p;
}

struct Reach {
  std::optional<CatchAttempt> attempt;
  Eigen::Vector3d setpoint_at_046 = Eigen::Vector3d::Zero();
  Eigen::Vector3d target_at_046 = Eigen::Vector3d::Zero();
};

// Targets at 1 kHz along the reach until 1 s; the ball estimate at 0.45 s.
Reach drive(Assistance& a, const Eigen::Vector3d& ball_offset) {
  Reach r;
  for (int i = 0; i <= 1000; ++i) {
    const double t = 0.001 * i;
    if (i == 450) a.on_ball(ball_at(t, ball_offset), true, 1);
    const Eigen::Vector3d target = intent::evaluate(reach, t).position_m;
    if (auto hit = a.on_target(at(t), target); hit && !r.attempt) r.attempt = hit;
    if (i == 460) {
      r.setpoint_at_046 = a.setpoint(target);
      r.target_at_046 = target;
    }
  }
  return r;
}

TEST(Assistance, SystemASendsTheOperatorsTargetAndOnlyPredicts) {
  Assistance a(AssistanceParams{}, straight_ball(), at(0.0));
  const Reach r = drive(a, Eigen::Vector3d::Zero());
  EXPECT_EQ((r.setpoint_at_046 - r.target_at_046).norm(), 0.0);
  ASSERT_TRUE(a.view().prediction.available());
  EXPECT_LT((a.view().prediction.endpoint_m - goal).norm(), 0.01);
  EXPECT_EQ(a.view().targets, 1001u);
  EXPECT_EQ(a.view().refused, 0u);
}

TEST(Assistance, SystemBSendsThePredictedEndpointBeforeTheHandGetsThere) {
  Assistance a(AssistanceParams{}, straight_ball(), at(0.0));
  a.set_system(AssistSystem::B);
  const Reach r = drive(a, Eigen::Vector3d::Zero());
  // At 0.46 s (65 % of the reach time) the hand is still 6 cm short; the setpoint is the goal within 1 cm.
  EXPECT_GT((r.target_at_046 - goal).norm(), 0.06);
  EXPECT_LT((r.setpoint_at_046 - goal).norm(), 0.01);
  // Before any prediction, the target itself.
  Assistance idle(AssistanceParams{}, straight_ball(), at(0.0));
  idle.set_system(AssistSystem::B);
  (void)idle.on_target(at(0.0), home);
  EXPECT_EQ((idle.setpoint(home) - home).norm(), 0.0);
}

TEST(Assistance, AReachEndingOnTheBallsPathIsACatchAttemptWithTheBallsWayToGo) {
  Assistance a(AssistanceParams{}, straight_ball(), at(0.0));
  const Reach r = drive(a, Eigen::Vector3d::Zero());
  ASSERT_TRUE(r.attempt.has_value());
  const double t = std::chrono::duration<double>(r.attempt->detected_at).count();
  EXPECT_GE(t, 0.45);  // once the ball is seen
  EXPECT_LT(t, 0.6);   // before the hand stops
  EXPECT_LT(r.attempt->distance_m, 0.10);
  EXPECT_NEAR(r.attempt->remaining_ball_s, 1.05 - t, 0.03);
  EXPECT_NEAR(r.attempt->remaining_ball_m, 5.0 * (1.05 - t), 0.15);
  EXPECT_TRUE(a.view().catch_attempt);
  // The next throw starts a new detection.
  a.on_ball(ball_at(1.2, Eigen::Vector3d(0.0, 0.3, 0.0)), true, 2);
  EXPECT_FALSE(a.view().catch_attempt);
}

// Thesis §4.6: C engages on a predicted input, a prediction of the operator's motion. A hand
// that came to rest on the ball's path before the throw was seen (held there from the last
// throw, as a held device reports it) has made no reach for this ball; its next reach has.
TEST(Assistance, AHandAtRestSinceBeforeTheThrowIsNoCatchAttemptItsNextReachIs) {
  Assistance a(AssistanceParams{}, straight_ball(), at(0.0));
  a.set_system(AssistSystem::C);
  const auto ball = [](double t_s) {
    models::BallEstimate e = ball_at(t_s, Eigen::Vector3d::Zero());
    e.state.position_m -= e.state.velocity_mps * 1.55;  // at the goal at 2.6 s
    return e;
  };
  // To the goal by 0.6 s, and held there: the predictor has seen it come to rest.
  for (int i = 0; i < 2000; ++i) (void)a.on_target(at(0.001 * i), intent::evaluate(reach, 0.001 * i).position_m);
  ASSERT_TRUE(a.view().prediction.available());
  ASSERT_EQ(a.view().prediction.phase, intent::MotionPhase::idle);
  ASSERT_LT((a.view().prediction.endpoint_m - goal).norm(), 0.001);
  // The throw is seen at 2.0 s; its path runs through the resting hand. No attempt while it rests.
  const intent::MinimumJerk nudge{goal, goal + Eigen::Vector3d(0.0, 0.03, 0.0), 2.2, 0.3};
  std::optional<CatchAttempt> attempt;
  for (int i = 2000; i <= 2600 && !attempt; ++i) {
    const double t = 0.001 * i;
    if (i % 20 == 0) a.on_ball(ball(t), true, 1);
    attempt = a.on_target(at(t), intent::evaluate(nudge, t).position_m);
    if (t < 2.2) {
      EXPECT_FALSE(attempt.has_value()) << "at " << t << " s, the hand not yet moving";
    }
  }
  // A 3 cm reach along the path from 2.2 s is one: detected once its peak is seen, C takes over.
  ASSERT_TRUE(attempt.has_value());
  const double t = std::chrono::duration<double>(attempt->detected_at).count();
  EXPECT_GT(t, 2.25);
  EXPECT_LT(t, 2.5);
  EXPECT_LT(attempt->distance_m, 0.10);
  EXPECT_TRUE(a.view().in_control);
}

TEST(Assistance, AReachBesideTheBallsPathIsNone) {
  Assistance a(AssistanceParams{}, straight_ball(), at(0.0));
  EXPECT_FALSE(drive(a, Eigen::Vector3d(0.0, 0.3, 0.0)).attempt.has_value());
  EXPECT_FALSE(a.view().catch_attempt);
  // Nor without a ball in flight.
  Assistance b(AssistanceParams{}, straight_ball(), at(0.0));
  for (int i = 0; i <= 1000; ++i) {
    EXPECT_FALSE(b.on_target(at(0.001 * i), intent::evaluate(reach, 0.001 * i).position_m).has_value());
  }
}

// The reach above as an XR controller samples it: 90 Hz, 1.5 mm of jitter
// per axis. When, within 6 cm, the prediction settles on the goal (s; 1 if never).
double settles_near_goal_s(HandInput input, std::uint64_t seed) {
  Assistance a(AssistanceParams{}, straight_ball(), at(0.0));
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> jitter(0.0, 0.0015);
  double since = 1.0;
  for (int i = 0; i <= 90; ++i) {
    const double t = i / 90.0;
    const Eigen::Vector3d target =
        intent::evaluate(reach, t).position_m + Eigen::Vector3d(jitter(rng), jitter(rng), jitter(rng));
    (void)a.on_target(at(t), target, input);
    EXPECT_EQ(a.view().input, input);
    const bool near = a.view().prediction.available() && (a.view().prediction.endpoint_m - goal).norm() <= 0.06;
    if (!near)
      since = 1.0;
    else if (since == 1.0)
      since = t;
  }
  return since;
}

TEST(Assistance, AnXrControllersTargetsHaveAPredictorTunedToTheirRateAndNoise) {
  // Over 21 noisy reaches, the XR predictor settles on the goal earlier
  // than the 1 kHz device's would on the same samples.
  std::vector<double> xr, device;
  for (std::uint64_t seed = 1; seed <= 21; ++seed) {
    xr.push_back(settles_near_goal_s(HandInput::xr, seed));
    device.push_back(settles_near_goal_s(HandInput::device, seed));
  }
  std::sort(xr.begin(), xr.end());
  std::sort(device.begin(), device.end());
  // Median (seen: 0.40 s against 0.58 s; the hand arrives at 0.6 s).
  EXPECT_LT(xr[10], 0.45);
  EXPECT_LT(xr[10], device[10] - 0.1);
  EXPECT_EQ(hand_input_of("xr"), HandInput::xr);
  EXPECT_EQ(hand_input_of("haptic"), HandInput::device);
  EXPECT_EQ(hand_input_of("pad"), HandInput::device);
}

TEST(Assistance, ASwitchOfInputStartsThatInputsPredictorAfresh) {
  Assistance a(AssistanceParams{}, straight_ball(), at(0.0));
  for (int i = 0; i <= 1000; ++i) (void)a.on_target(at(0.001 * i), intent::evaluate(reach, 0.001 * i).position_m);
  ASSERT_TRUE(a.view().prediction.available());
  // The first XR sample: that predictor has seen nothing yet.
  (void)a.on_target(at(1.01), goal, HandInput::xr);
  EXPECT_EQ(a.view().input, HandInput::xr);
  EXPECT_EQ(a.view().prediction.status, intent::PredictionStatus::too_few_samples);
  EXPECT_EQ(a.view().targets, 1002u);
}

TEST(Assistance, BadParametersAreNamed) {
  AssistanceParams p;
  p.trajectory_points = 1;
  EXPECT_THROW(Assistance(p, straight_ball(), at(0.0)), Error);
  p = AssistanceParams{};
  p.intent.threshold_m = -1.0;
  EXPECT_THROW(Assistance(p, straight_ball(), at(0.0)), Error);
  EXPECT_EQ(assist_system("B"), AssistSystem::B);
  EXPECT_EQ(assist_system("D"), AssistSystem::D);
  EXPECT_EQ(to_string(AssistSystem::C), "C");
  EXPECT_FALSE(assist_system("automatic").has_value());
}

TEST(Assistance, SystemCTakesTheArmAtADetectedAttemptToTheBallsPathNearestTheCanUntilTheBallHasPassed) {
  Assistance a(AssistanceParams{}, straight_ball(), at(0.0));
  a.set_system(AssistSystem::C);
  EXPECT_FALSE(a.takeover_point(at(0.3), home).has_value());  // nothing detected yet
  const Reach r = drive(a, Eigen::Vector3d::Zero());
  ASSERT_TRUE(r.attempt.has_value());
  EXPECT_TRUE(a.view().in_control);
  EXPECT_EQ(a.view().takeovers, 1u);
  // The path runs along x at the goal's y and z: its point nearest a rim at (0.6, 0.0, 1.5) is (0.6, 0.15, 1.55).
  const auto p = a.takeover_point(at(1.0), Eigen::Vector3d(0.6, 0.0, 1.5));
  ASSERT_TRUE(p.has_value());
  EXPECT_LT((*p - Eigen::Vector3d(0.6, goal.y(), goal.z())).norm(), 1e-6);
  // While it has the arm the operator's own setpoint is still the target (for when it gives the arm back).
  EXPECT_EQ((a.setpoint(home) - home).norm(), 0.0);
  // The ball is at the goal at 1.05 s: with the rim there, the stage has the arm until the ball has passed it.
  EXPECT_TRUE(a.takeover_point(at(1.04), goal).has_value());
  EXPECT_FALSE(a.takeover_point(at(1.06), goal).has_value());
  EXPECT_FALSE(a.view().in_control);
  EXPECT_FALSE(a.takeover_point(at(1.04), goal).has_value());  // given back for good
}

TEST(Assistance, SystemCGivesTheArmBackAtTheLatest150msAfterTheBallPassedThePredictedEndpoint) {
  Assistance a(AssistanceParams{}, straight_ball(), at(0.0));
  a.set_system(AssistSystem::C);
  ASSERT_TRUE(drive(a, Eigen::Vector3d::Zero()).attempt.has_value());
  // A rim far up the path (the ball still coming to it) keeps the arm only until 1.05 + 0.15 s.
  const Eigen::Vector3d up_the_path = goal + Eigen::Vector3d(-2.0, 0.0, 0.0);
  EXPECT_TRUE(a.takeover_point(at(1.19), up_the_path).has_value());
  EXPECT_FALSE(a.takeover_point(at(1.21), up_the_path).has_value());
}

TEST(Assistance, SystemCGivesTheArmBackWhenTheThrowIsOverOrANewOneFlies) {
  for (const bool new_throw : {false, true}) {
    Assistance a(AssistanceParams{}, straight_ball(), at(0.0));
    a.set_system(AssistSystem::D);  // the same takeover as C; only the console's arm differs
    ASSERT_TRUE(drive(a, Eigen::Vector3d::Zero()).attempt.has_value());
    ASSERT_TRUE(a.view().in_control);
    if (new_throw) {
      a.on_ball(ball_at(1.0, Eigen::Vector3d::Zero()), true, 2);
    } else {
      a.throw_over();
    }
    EXPECT_FALSE(a.view().in_control);
    EXPECT_FALSE(a.takeover_point(at(1.0), goal).has_value());
  }
}

TEST(Assistance, SystemsAAndBNeverTakeTheArm) {
  for (const AssistSystem s : {AssistSystem::A, AssistSystem::B}) {
    Assistance a(AssistanceParams{}, straight_ball(), at(0.0));
    a.set_system(s);
    ASSERT_TRUE(drive(a, Eigen::Vector3d::Zero()).attempt.has_value());  // detected and recorded all the same
    EXPECT_FALSE(a.view().in_control);
    EXPECT_FALSE(a.takeover_point(at(0.9), goal).has_value());
  }
}

}  // namespace
}  // namespace leadtime::server
