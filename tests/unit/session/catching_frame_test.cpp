#include "server/session/session.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/support/catching_rig.hpp"

namespace leadtime {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;
using testing::CatchingRig;

json frame_of(const CatchingRig& rig) {
  return server::snapshot_json(rig.session->snapshot(rig.now), rig.session->receive_counters(), 0, 0);
}

void expect_vector(const json& j, const Eigen::Vector3d& v, double tolerance = 1e-12) {
  ASSERT_TRUE(j.is_array());
  ASSERT_EQ(j.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_NEAR(j[i].get<double>(), v[static_cast<Eigen::Index>(i)], tolerance);
}

double norm_of(const json& j) { return std::hypot(j[0].get<double>(), j[1].get<double>(), j[2].get<double>()); }

TEST(CatchingFrame, AnEmptyRoomHasTheArmAndNullsForBallTrajectoryAndLastThrow) {
  CatchingRig rig;
  rig.start_synced();
  const json frame = frame_of(rig);
  ASSERT_TRUE(frame.contains("catching"));
  const json& c = frame["catching"];
  ASSERT_EQ(c["arm"]["joints_rad"].size(), 6u);
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_NEAR(c["arm"]["joints_rad"][i].get<double>(), rig.arm->arm->home_rad[static_cast<Eigen::Index>(i)], 1e-12);
  }
  EXPECT_EQ(c["arm"]["assisted"], false);
  EXPECT_EQ(c["arm"]["mode"], "automatic");
  EXPECT_EQ(c["informed"], true);
  for (const char* name : {"ball", "trajectory", "last_throw"}) {
    ASSERT_TRUE(c.contains(name)) << name << " must be present";
    EXPECT_TRUE(c[name].is_null()) << name;
  }
  EXPECT_GT(c["link"]["arm_commands_sent"].get<int>(), 0);
}

TEST(CatchingFrame, TheUninformedSettingReachesTheFrame) {
  CatchingRig rig;
  rig.config.catching.informed = false;
  rig.start();
  EXPECT_EQ(frame_of(rig)["catching"]["informed"], false);
}

TEST(CatchingFrame, BallTrajectoryAndLastThrowCarryTheirNumbers) {
  CatchingRig rig;
  rig.start_synced();
  rig.simulate_arm();
  wire::BallEstimateMessage m;
  m.estimate_time = rig.agent_now();
  m.throw_number = 2;
  m.flags = wire::ball_valid | wire::ball_in_flight;
  const double p[3] = {4.0, 0.0, 1.5};
  const double v[3] = {-5.5, 0.0, 3.0};
  for (int i = 0; i < 3; ++i) {
    m.position_m[i] = p[i];
    m.velocity_mps[i] = v[i];
  }
  for (int i = 0, k = 0; i < 6; ++i) {
    for (int j = i; j < 6; ++j, ++k) m.covariance[k] = i == j ? 1e-4 : 0.0;
  }
  rig.agent_send(m);
  wire::ArmState a = rig.arm_state();
  a.last_throw_number = 1;
  a.last_verdict = wire::ThrowVerdict::missed;
  a.last_closest_m = 0.125;
  rig.agent_send(a);
  rig.run(40ms);

  const auto snap = rig.session->snapshot(rig.now);
  const json c = server::snapshot_json(snap, rig.session->receive_counters(), 0, 0)["catching"];
  const auto& ball = snap.catching->ball->estimate;
  expect_vector(c["ball"]["position_m"], ball.state.position_m);
  expect_vector(c["ball"]["velocity_mps"], ball.state.velocity_mps);
  EXPECT_EQ(c["ball"]["in_flight"], true);
  EXPECT_EQ(c["ball"]["throw_number"], 2);

  const json& t = c["trajectory"];
  ASSERT_TRUE(t.is_array());
  ASSERT_EQ(t.size(), snap.catching->trajectory.size());
  ASSERT_GT(t.size(), 10u);
  ASSERT_LE(t.size(), 200u);
  expect_vector(t[0]["centre_m"], ball.state.position_m);
  EXPECT_DOUBLE_EQ(t[0]["t_s"].get<double>(), 0.0);
  for (std::size_t i = 0; i < t.size(); ++i) {
    const json& s = t[i];
    if (i > 0) {
      EXPECT_GT(s["t_s"].get<double>(), t[i - 1]["t_s"].get<double>());
    }
    EXPECT_NEAR(norm_of(s["direction"]), 1.0, 1e-9);
    EXPECT_NEAR(norm_of(s["ellipse"]["axis_a"]), 1.0, 1e-9);
    EXPECT_NEAR(norm_of(s["ellipse"]["axis_b"]), 1.0, 1e-9);
    ASSERT_EQ(s["ellipse"]["semi_axes_m"].size(), 2u);
    EXPECT_GE(s["ellipse"]["semi_axes_m"][1].get<double>(), 0.0);
    EXPECT_GE(s["ellipse"]["semi_axes_m"][0].get<double>(), s["ellipse"]["semi_axes_m"][1].get<double>());
  }
  // 2σ of about 1 cm at the start: a little over 2 cm.
  EXPECT_NEAR(t[0]["ellipse"]["semi_axes_m"][0].get<double>(), 0.02, 0.005);

  EXPECT_EQ(c["last_throw"]["throw_number"], 1);
  EXPECT_EQ(c["last_throw"]["caught"], false);
  EXPECT_DOUBLE_EQ(c["last_throw"]["closest_m"].get<double>(), 0.125);
  EXPECT_EQ(c["link"]["ball_estimates_received"], 1);
  EXPECT_EQ(c["link"]["ball_estimates_refused"], 0);
}

TEST(CatchingFrame, ADrivingRoomsFrameHasNoCatchingBlock) {
  CatchingRig rig;
  rig.arm.reset();
  rig.start_synced();
  const json frame = frame_of(rig);
  EXPECT_FALSE(frame.contains("catching"));
  EXPECT_TRUE(frame.contains("robot"));
  EXPECT_TRUE(frame.contains("command"));
}

}  // namespace
}  // namespace leadtime
