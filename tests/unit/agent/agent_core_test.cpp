#include "robot_agent/agent_core.hpp"

#include <gtest/gtest.h>

#include <array>
#include <memory>
#include <string>

#include "robot_agent/sim_robot.hpp"
#include "tests/support/link_ends.hpp"
#include "shared/world/world_map.hpp"
#include "shared/core/program.hpp"

namespace leadtime::agent {
namespace {

using namespace std::chrono_literals;
using std::chrono::nanoseconds;

struct Link {
  std::array<std::byte, 32> secret = [] {
    std::array<std::byte, 32> s{};
    for (std::size_t i = 0; i < s.size(); ++i) s[i] = static_cast<std::byte>(7 * i + 1);
    return s;
  }();
  wire::LinkKey key{secret};
};

AgentCoreOptions logging(bool log) {
  AgentCoreOptions options;
  options.log_collisions = log;
  return options;
}

SimRobotParams in_a_box() {
  SimRobotParams params;
  // A wall 2.75 m ahead of the start for a robot of radius 0.25 m.
  params.world = std::make_shared<const world::CollisionWorld>(
      world::parse_world_map("leadtime-map 1\nroom box -1 -2 3 -2 3 2 -1 2\n", "box.map"), 0.25);
  return params;
}

TEST(AgentCoreCollisions, TheTruePoseReportCarriesTheCollisionCount) {
  const Link link;
  const wire::LinkKey& key = link.key;
  SimRobot robot(in_a_box());
  AgentCore agent(logging(false), robot, key, 0ns);
  testing::ServerEnd server(key, 1);
  server.handshake(agent, 0ns);

  std::uint32_t reported = 0;
  int truths = 0;
  std::uint64_t command = 0;
  for (nanoseconds t{0}; t < 6s; t += 10ms) {
    if (t % 20ms == 0ns) {
      wire::DriveCommand c;
      c.exec_time = t + 50ms;
      c.speed_mps = 1.0;
      c.sequence = ++command;
      ASSERT_TRUE(server.push(t, c));
      server.deliver(agent, t);
    }
    agent.advance(t);
    agent.drain([&](std::span<const std::byte> bytes) {
      wire::Datagram d;
      if (server.open(bytes, d) != wire::ReceiveVerdict::ok) return;
      if (const auto* g = std::get_if<wire::GroundTruth>(&d.payload)) {
        EXPECT_GE(g->collisions, reported);  // a count never goes down
        reported = g->collisions;
        ++truths;
        EXPECT_LE(g->x_m, 2.75 + 1e-9);
      }
    });
  }
  EXPECT_GT(truths, 100);  // 20 Hz for 6 s
  EXPECT_EQ(robot.collisions(), 1u);
  EXPECT_EQ(reported, 1u);
  EXPECT_NEAR(robot.truth().x_m, 2.75, 1e-9);
}

TEST(AgentCoreCollisions, EachCollisionIsLoggedWithWhereItHappened) {
  const Link link;
  SimRobot robot(in_a_box());
  AgentCore agent(logging(true), robot, link.key, 0ns);
  testing::ServerEnd server(link.key, 1);
  server.handshake(agent, 0ns);
  // Whole lines to compare: the program's name and the message, without the time and level.
  init_logging("leadtime-agent", spdlog::level::info, "%n: %v");
  ::testing::internal::CaptureStderr();
  std::uint64_t command = 0;
  for (nanoseconds t{0}; t < 6s; t += 10ms) {
    if (t % 20ms == 0ns) {
      wire::DriveCommand c;
      c.exec_time = t + 50ms;
      c.speed_mps = 1.0;
      c.sequence = ++command;
      ASSERT_TRUE(server.push(t, c));
      server.deliver(agent, t);
    }
    agent.advance(t);
    agent.drain([](std::span<const std::byte>) {});
  }
  const std::string log = ::testing::internal::GetCapturedStderr();
  EXPECT_EQ(log, "leadtime-agent: collision 1 with 'box' at x 2.750 m, y 0.000 m, heading 0.0 deg\n");
}

}  // namespace
}  // namespace leadtime::agent
