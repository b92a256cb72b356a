// A recording of a whole session's datagrams, replayed at a restarted agent
// 15 minutes later from another address: the agent core acts on none of it.
#include <gtest/gtest.h>

#include <vector>

#include "robot_agent/agent_core.hpp"
#include "robot_agent/sim_robot.hpp"
#include "tests/support/closed_loop.hpp"

namespace leadtime::agent {
namespace {

using namespace std::chrono_literals;
using std::chrono::nanoseconds;

TEST(AgentReplay, ARestartedAgentActsOnNoneOfARecordedSession) {
  testing::ClosedLoop loop;
  std::vector<std::vector<std::byte>> recording;
  loop.capture_up = &recording;
  loop.start();
  loop.run(2s);  // handshake, clock sync
  loop.run(2s, [&] { loop.input(1.0, 0.0); });
  loop.run(1s, [&] { loop.input(0.0, 0.0); });
  ASSERT_GT(loop.agent->counters().commands_executed.load(), 60u);
  ASSERT_GT(loop.robot->truth().x_m, 1.5);

  // The agent restarts; the recording comes back 15 minutes later, from another address.
  SimRobot robot(loop.robot_params);
  AgentCore fresh(loop.agent_options, robot, loop.key, loop.now + 15min);
  const auto attacker = testing::server_address(9999);
  int sent = 0;
  int welcomes = 0;
  nanoseconds t = loop.now + 15min;
  for (const auto& b : recording) {
    (void)fresh.on_datagram(t, b, attacker);
    welcomes += !fresh.reply().empty();
    fresh.advance(t);
    fresh.drain([&](std::span<const std::byte>) { ++sent; });
    t += 1ms;
  }
  fresh.advance(t + 1s);
  fresh.drain([&](std::span<const std::byte>) { ++sent; });
  const auto& c = fresh.counters();
  const auto& r = fresh.receive_counters();
  EXPECT_EQ(c.commands_received.load(), 0u);
  EXPECT_EQ(c.commands_executed.load(), 0u);
  EXPECT_EQ(c.time_requests.load(), 0u);
  EXPECT_EQ(sent, 0);                                             // no report to anyone
  EXPECT_EQ(fresh.peer(), nullptr);                               // and no one to report to
  EXPECT_EQ(robot.truth().x_m, 0.0);                              // the robot never moved
  EXPECT_EQ(r.accepted(), static_cast<std::uint64_t>(welcomes));  // the hellos alone, each answered
  EXPECT_GE(welcomes, 1);
  EXPECT_EQ(r.get(wire::ReceiveVerdict::unbound), recording.size() - static_cast<std::size_t>(welcomes));
}

TEST(AgentReplay, ACommandMoreThanTheWatchdogGracePastIsRefusedAndCounted) {
  testing::ClosedLoop loop;
  loop.start();
  loop.run(2s);
  loop.run(1s, [&] { loop.input(0.5, 0.0); });
  const auto before = loop.agent->counters().commands_expired.load();
  EXPECT_EQ(before, 0u);
  const auto executed = loop.agent->counters().commands_executed.load();
  // The commands' way slows to 600 ms, far more than τv (100 ms) and the grace (150 ms):
  // each command arrives 500 ms past its execution time and is refused, not run at once.
  loop.up = std::make_unique<link::LinkEmulator>(link::LinkProfile::parse("delay=600ms"));
  loop.run(2s, [&] { loop.input(0.5, 0.0); });
  EXPECT_GT(loop.agent->counters().commands_expired.load(), 20u);  // 20 Hz for the 1.4 s whose commands arrive
  EXPECT_EQ(loop.agent->counters().commands_executed.load(), executed);
  EXPECT_EQ(loop.agent->receive_counters().get(wire::ReceiveVerdict::expired),
            loop.agent->counters().commands_expired.load());
}

}  // namespace
}  // namespace leadtime::agent
