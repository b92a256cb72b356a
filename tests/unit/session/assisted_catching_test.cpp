// Systems A, C and D on a catching session in closed loop (virtual clock,
// tests/support/catching_rig.hpp): the agent's arm executes the session's
// commands; a ball flies into the window, and the operator reaches, on a
// minimum-jerk path, to 8 cm beside its path. Under A the can ends there;
// under C the session takes the arm at the detected attempt and puts the can
// on the ball's path; under D the arm does the same while the console is
// shown the arm the operator's own targets move.

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>

#include "server/intent/minimum_jerk.hpp"
#include "server/session/assistance.hpp"
#include "server/session/catching_room.hpp"
#include "shared/models/ball_filter.hpp"
#include "tests/support/catching_rig.hpp"

namespace leadtime::server {
namespace {

using namespace std::chrono_literals;
using std::chrono::nanoseconds;
using testing::CatchingRig;

struct Outcome {
  double arm_miss_m = 1e9;    // the closest the agent's can rim came to the ball
  double shown_miss_m = 1e9;  // the same for the arm the console showed τv ahead, against the ball τv ahead
  int takeovers = 0;
  int releases = 0;
  int intents = 0;
};

Outcome throw_and_reach(AssistSystem system) {
  CatchingRig rig;
  rig.start_synced();
  rig.simulate_arm();
  CatchingRoom& link = *rig.session->room_as<server::CatchingRoom>();
  link.set_assist_system(system);
  const models::ArmPlacement& arm = *rig.arm;
  const models::CanPose can_home = models::can_pose(arm, arm.arm->home_rad);
  const Eigen::Vector3d home_base = can_home.rim_centre_m - arm.arm->can_depth_m * can_home.axis;

  // The operator holds home for a second, the arm settles there.
  const auto hold = [&](const Eigen::Vector3d& base) {
    (void)rig.session->on_arm_target(rig.now, {0, 0.0, base, "script"});
  };
  rig.run(1s, [&] { hold(home_base); });

  // The ball: launched now from the launcher's mouth, aimed (without drag) 5 cm
  // to the side of and 5 cm above the rim's home position 0.8 s later; it flies
  // with the session's own drag and gravity.
  const models::BallFilterParams ball_params;
  const Eigen::Vector3d through = can_home.rim_centre_m + Eigen::Vector3d(0.0, 0.05, 0.05);
  const Eigen::Vector3d mouth(4.65, 0.0, 1.15);
  models::BallEstimate truth;
  truth.state.position_m = mouth;
  truth.state.velocity_mps = (through - mouth) / 0.8;
  truth.state.velocity_mps.z() += 0.5 * 9.81 * 0.8;
  truth.covariance = models::BallCovariance::Identity() * 1e-6;
  truth.time = rig.now;
  truth.valid = true;
  const nanoseconds launch = rig.now;
  const auto ball_at = [&](nanoseconds t) { return models::predict_ball(ball_params, truth, t).state.position_m; };
  // Drag slows it: where it really crosses the rim's plane.
  nanoseconds crossing = launch;
  while (ball_at(crossing).x() > can_home.rim_centre_m.x()) crossing += 1ms;
  const Eigen::Vector3d crossed = ball_at(crossing);

  // The operator: 0.15 s after the launch, a 0.4 s reach that ends with the rim 8 cm beside the ball's path.
  const Eigen::Vector3d aside = crossed + Eigen::Vector3d(0.0, 0.08, 0.0);
  const intent::MinimumJerk operator_reach{home_base, aside - arm.arm->can_depth_m * can_home.axis, 0.15, 0.40};
  nanoseconds next_estimate = rig.now;
  Outcome out;
  rig.run(1500ms, [&] {
    const double t = std::chrono::duration<double>(rig.now - launch).count();
    hold(intent::evaluate(operator_reach, t).position_m);
    if (rig.now >= next_estimate && t < 1.0) {
      // The agent's estimate of the ball now, every 20 ms.
      const models::BallEstimate e = models::predict_ball(ball_params, truth, rig.now);
      wire::BallEstimateMessage m;
      m.estimate_time = rig.agent_now();
      m.throw_number = 1;
      m.flags = wire::ball_valid | wire::ball_in_flight;
      for (int i = 0; i < 3; ++i) {
        m.position_m[i] = e.state.position_m[i];
        m.velocity_mps[i] = e.state.velocity_mps[i];
      }
      const int diagonal[] = {0, 6, 11, 15, 18, 20};
      for (const int k : diagonal) m.covariance[k] = 1e-6;
      rig.agent_send(m);
      next_estimate += 20ms;
    }
    // The closest the real arm's rim comes to the ball, and the closest the rim the console shows
    // (the arm τv ahead) comes to the ball τv ahead.
    if (t > 0.2 && t < 1.2) {
      const nanoseconds tau = rig.session->virtual_delay();
      const double miss = (models::can_pose(arm, rig.agent_arm->state().q_rad).rim_centre_m - ball_at(rig.now)).norm();
      const CatchingSnapshot shown = link.snapshot(rig.now, tau);
      const double shown_miss = (models::can_pose(arm, shown.joints_rad).rim_centre_m - ball_at(rig.now + tau)).norm();
      out.arm_miss_m = std::min(out.arm_miss_m, miss);
      out.shown_miss_m = std::min(out.shown_miss_m, shown_miss);
    }
  });
  out.takeovers = rig.records.count("assist_takeover");
  out.releases = rig.records.count("assist_release");
  out.intents = rig.records.count("catch_intent");
  return out;
}

TEST(AssistedCatching, UnderATheCanEndsWhereTheOperatorPutItBesideTheBall) {
  const Outcome a = throw_and_reach(AssistSystem::A);
  EXPECT_EQ(a.intents, 1);  // detected and recorded, nothing more
  EXPECT_EQ(a.takeovers, 0);
  EXPECT_GT(a.arm_miss_m, 0.07);  // the 8 cm the operator left
  EXPECT_LT(a.arm_miss_m, 0.09);
}

TEST(AssistedCatching, UnderCTheSessionTakesTheArmOntoTheBallsPathAndGivesItBack) {
  const Outcome c = throw_and_reach(AssistSystem::C);
  EXPECT_EQ(c.intents, 1);
  EXPECT_EQ(c.takeovers, 1);
  EXPECT_EQ(c.releases, 1);
  EXPECT_LT(c.arm_miss_m, 0.01);
  EXPECT_LT(c.shown_miss_m, 0.01);  // the console shows the assisted arm
}

TEST(AssistedCatching, UnderDTheArmIsAssistedButTheConsoleShowsTheOperatorsOwn) {
  const Outcome d = throw_and_reach(AssistSystem::D);
  EXPECT_EQ(d.takeovers, 1);
  EXPECT_LT(d.arm_miss_m, 0.01);
  EXPECT_GT(d.shown_miss_m, 0.07);  // as far beside the ball as the operator's reach ended
}

}  // namespace
}  // namespace leadtime::server
