// The agent core in a catching room: arm commands and throw requests in,
// the ball estimate and arm state out at 50 Hz, over the signed link.
#include <gtest/gtest.h>

#include <array>
#include <string>

#include "robot_agent/agent_core.hpp"
#include "robot_agent/catching/catching_site.hpp"
#include "shared/world/world_map.hpp"
#include "tests/support/link_ends.hpp"
#include "tests/support/test_key.hpp"

namespace leadtime::agent {
namespace {

using namespace std::chrono_literals;
using std::chrono::nanoseconds;

struct Link {
  wire::LinkKey key = testing::test_key();
};

AgentCoreOptions quiet() {
  AgentCoreOptions options;
  options.log_collisions = false;
  return options;
}

CatchingSiteParams catching_room(std::uint64_t seed = 5) {
  return simulated_catching_site(world::load_world_map(std::string(LEADTIME_MAPS_DIR) + "/catching.map"),
                                 std::string(LEADTIME_PATTERNS_DIR) + "/catching-window.throws",
                                 std::string(LEADTIME_CALIBRATIONS_DIR) + "/sim_stereo.yml", seed);
}

struct Reports {
  int ball_estimates = 0;
  int ball_valid = 0;
  int arm_states = 0;
  int assisted = 0;
  wire::ArmState last_arm;
  wire::BallEstimateMessage last_valid_ball;
  int other = 0;
};

TEST(AgentCatching, ThrowsOnRequestCatchesAutomaticallyAndReportsAt50Hz) {
  const Link link;
  CatchingSite site(catching_room(), 0ns);
  AgentCore agent(quiet(), site, link.key, 0ns);
  ASSERT_EQ(site.kind(), RobotKind::catching);
  testing::ServerEnd server(link.key, 1);
  server.handshake(agent, 0ns);
  Reports r;
  std::uint64_t sequence = 0;
  for (nanoseconds t{0}; t < 3s; t += 10ms) {
    if (t % 20ms == 0ns) {
      wire::ArmCommand c;
      c.exec_time = t + 100ms;
      c.sequence = ++sequence;
      c.mode = wire::ArmMode::automatic;
      ASSERT_TRUE(server.push(t, c));
      // The server repeats its request until the agent says it fired.
      if (r.last_arm.throws_fired < 1) {
        ASSERT_TRUE(server.push(t, wire::ThrowRequest{1}));
      }
      server.drain(
          [&](std::span<const std::byte> bytes) { EXPECT_TRUE(agent.on_datagram(t, bytes, server.address())); });
    }
    agent.advance(t);
    agent.drain([&](std::span<const std::byte> bytes) {
      wire::Datagram d;
      ASSERT_EQ(server.open(bytes, d), wire::ReceiveVerdict::ok);
      if (const auto* b = std::get_if<wire::BallEstimateMessage>(&d.payload)) {
        ++r.ball_estimates;
        EXPECT_NE(b->flags & wire::ball_simulated, 0u);
        if ((b->flags & wire::ball_valid) != 0) {
          ++r.ball_valid;
          r.last_valid_ball = *b;
        }
      } else if (const auto* a = std::get_if<wire::ArmState>(&d.payload)) {
        ++r.arm_states;
        if ((a->flags & wire::arm_assisted) != 0) ++r.assisted;
        r.last_arm = *a;
      } else {
        ++r.other;
      }
    });
  }
  // 3 s at 50 Hz, once the first datagram made the session (t = 0).
  EXPECT_NEAR(r.ball_estimates, 150, 1);
  EXPECT_EQ(r.arm_states, r.ball_estimates);
  EXPECT_EQ(r.other, 0);  // no odometry or true pose from a catching site
  EXPECT_GE(r.ball_valid, 20);
  EXPECT_GE(r.assisted, 10);
  EXPECT_EQ(r.last_valid_ball.throw_number, 1u);
  // The covariance's upper triangle: position variances first on the diagonal.
  EXPECT_GT(r.last_valid_ball.covariance[0], 0.0);
  EXPECT_LT(r.last_valid_ball.covariance[0], 1e-3);
  EXPECT_EQ(r.last_arm.throws_fired, 1u);
  EXPECT_EQ(r.last_arm.last_throw_number, 1u);
  EXPECT_EQ(r.last_arm.last_verdict, wire::ThrowVerdict::caught) << "closest " << r.last_arm.last_closest_m;
  EXPECT_GT(r.last_arm.last_command_sequence, 140u);
  EXPECT_EQ(agent.counters().wrong_site_messages.load(), 0u);
}

TEST(AgentCatching, DriveCommandsAtACatchingSiteAreCountedAndIgnored) {
  const Link link;
  CatchingSite site(catching_room(), 0ns);
  AgentCore agent(quiet(), site, link.key, 0ns);
  testing::ServerEnd server(link.key, 1);
  server.handshake(agent, 0ns);
  wire::DriveCommand c;
  c.exec_time = 50ms;
  c.speed_mps = 1.0;
  c.sequence = 1;
  ASSERT_TRUE(server.push(0ns, c));
  server.drain(
      [&](std::span<const std::byte> bytes) { EXPECT_TRUE(agent.on_datagram(0ns, bytes, server.address())); });
  agent.advance(1s);
  EXPECT_EQ(agent.counters().wrong_site_messages.load(), 1u);
  EXPECT_EQ(agent.counters().commands_received.load(), 0u);
  EXPECT_EQ(agent.counters().commands_executed.load(), 0u);  // nothing drove
}

TEST(AgentCatching, ArmCommandsWaitForTheirExecutionTime) {
  const Link link;
  CatchingSite site(catching_room(3), 0ns);
  AgentCore agent(quiet(), site, link.key, 0ns);
  testing::ServerEnd server(link.key, 1);
  server.handshake(agent, 0ns);
  const Eigen::Vector3d target(0.40, 0.15, 1.55);
  const auto command = [&](nanoseconds exec_time, std::uint64_t sequence, wire::ArmMode mode) {
    wire::ArmCommand c;
    c.exec_time = exec_time;
    c.sequence = sequence;
    c.mode = mode;
    for (int i = 0; i < 3; ++i) c.target_m[i] = target[i];
    ASSERT_TRUE(server.push(0ns, c));
  };
  command(500ms, 7, wire::ArmMode::operator_target);
  command(400ms, 6, wire::ArmMode::home);  // older: refused
  server.drain(
      [&](std::span<const std::byte> bytes) { EXPECT_TRUE(agent.on_datagram(0ns, bytes, server.address())); });
  EXPECT_EQ(agent.counters().arm_commands_stale.load(), 1u);
  agent.advance(499ms);
  EXPECT_EQ(site.arm().state().qd_radps.norm(), 0.0);
  agent.advance(520ms);
  EXPECT_GT(site.arm().state().qd_radps.norm(), 0.1);
  // In the agent's own small steps: a jump of more than a second is a clock step, not simulated.
  for (nanoseconds t = 520ms; t <= 2s; t += 10ms) agent.advance(t);
  wire::ArmState last;
  agent.drain([&](std::span<const std::byte> bytes) {
    wire::Datagram d;
    ASSERT_EQ(server.open(bytes, d), wire::ReceiveVerdict::ok);
    if (const auto* a = std::get_if<wire::ArmState>(&d.payload)) last = *a;
  });
  EXPECT_EQ(last.last_command_sequence, 7u);
  const auto& pl = site.params().placement;
  const Eigen::Vector3d base =
      (pl.room_T_base * models::forward_kinematics(*pl.arm, site.arm().state().q_rad)[models::arm_joints])
          .translation();
  EXPECT_LT((base - target).norm(), 1e-6);
}

}  // namespace
}  // namespace leadtime::agent
