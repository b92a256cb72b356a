#include "robot_agent/command_schedule.hpp"

#include <gtest/gtest.h>

namespace leadtime::agent {
namespace {

using namespace std::chrono_literals;

TimedCommand cmd(std::uint64_t seq, std::chrono::nanoseconds exec, double v = 1.0) {
  return TimedCommand{seq, exec, {v, 0.0}};
}

TEST(CommandSchedule, HoldsACommandUntilItsExecutionTime) {
  CommandSchedule s(2s);
  EXPECT_EQ(s.admit(cmd(1, 1100ms), 1000ms), Admission::held);
  EXPECT_FALSE(s.take_due(1099ms).has_value());
  const auto due = s.take_due(1100ms);
  ASSERT_TRUE(due.has_value());
  EXPECT_EQ(due->sequence, 1u);
  EXPECT_EQ(s.held(), 0u);
}

TEST(CommandSchedule, LateCommandsAreDueAtOnceAndCounted) {
  CommandSchedule s(2s);
  EXPECT_EQ(s.admit(cmd(1, 900ms), 1000ms), Admission::late);
  EXPECT_TRUE(s.take_due(1000ms).has_value());
}

TEST(CommandSchedule, StaleAndFarFutureCommandsAreIgnored) {
  CommandSchedule s(2s);
  EXPECT_EQ(s.admit(cmd(5, 1100ms), 1000ms), Admission::held);
  EXPECT_EQ(s.admit(cmd(5, 1100ms), 1000ms), Admission::duplicate);  // a repeated copy
  EXPECT_EQ(s.admit(cmd(6, 3100ms), 1000ms), Admission::too_far_ahead);
  ASSERT_TRUE(s.take_due(1100ms).has_value());
  // Command 5 has run: anything up to it is stale now.
  EXPECT_EQ(s.admit(cmd(5, 1100ms), 1100ms), Admission::stale);
  EXPECT_EQ(s.admit(cmd(4, 1200ms), 1100ms), Admission::stale);
  EXPECT_EQ(s.held(), 0u);
}

TEST(CommandSchedule, CommandsReorderedByJitterAreStillRunInTurn) {
  CommandSchedule s(2s);
  EXPECT_EQ(s.admit(cmd(2, 1150ms, 0.2), 1000ms), Admission::held);
  EXPECT_EQ(s.admit(cmd(1, 1100ms, 0.1), 1010ms), Admission::held);  // overtaken on the way
  EXPECT_EQ(s.admit(cmd(3, 1200ms, 0.3), 1020ms), Admission::held);
  for (const auto& [t, expected] : {std::pair{1100ms, 1u}, std::pair{1150ms, 2u}, std::pair{1200ms, 3u}}) {
    const auto due = s.take_due(t);
    ASSERT_TRUE(due.has_value());
    EXPECT_EQ(due->sequence, expected);
  }
}

TEST(CommandSchedule, TakesTheNewestDueCommandAndDropsOlderOnes) {
  CommandSchedule s(2s);
  ASSERT_EQ(s.admit(cmd(1, 1050ms, 0.1), 1000ms), Admission::held);
  ASSERT_EQ(s.admit(cmd(2, 1100ms, 0.2), 1000ms), Admission::held);
  ASSERT_EQ(s.admit(cmd(3, 1150ms, 0.3), 1000ms), Admission::held);
  const auto due = s.take_due(1120ms);
  ASSERT_TRUE(due.has_value());
  EXPECT_EQ(due->sequence, 2u);
  EXPECT_DOUBLE_EQ(due->command.speed_mps, 0.2);
  EXPECT_EQ(s.held(), 1u);
}

TEST(CommandSchedule, ExtremeExecutionTimesAreHandledWithoutOverflow) {
  CommandSchedule s(2s);
  constexpr auto lowest = std::chrono::nanoseconds::min();
  constexpr auto highest = std::chrono::nanoseconds::max();
  EXPECT_EQ(s.admit(cmd(1, highest), 1000ms), Admission::too_far_ahead);
  EXPECT_EQ(s.admit(cmd(2, lowest), 1000ms), Admission::late);
}

TEST(CommandSchedule, ResetStartsANewSequence) {
  CommandSchedule s(2s);
  ASSERT_EQ(s.admit(cmd(500, 1100ms), 1000ms), Admission::held);
  s.reset();
  EXPECT_EQ(s.held(), 0u);
  EXPECT_EQ(s.admit(cmd(1, 1100ms), 1000ms), Admission::held);
}

TEST(CommandSchedule, BoundedQueueRefusesBeyondItsLimit) {
  CommandSchedule s(10s);
  for (std::uint64_t i = 1; i <= CommandSchedule::queue_limit; ++i) {
    ASSERT_EQ(s.admit(cmd(i, 5s), 0s), Admission::held);
  }
  EXPECT_EQ(s.admit(cmd(CommandSchedule::queue_limit + 1, 5s), 0s), Admission::queue_full);
}

TimedArmCommand arm_cmd(std::uint64_t seq, std::chrono::nanoseconds exec) {
  return TimedArmCommand{seq, exec, models::ArmControl::target, Eigen::Vector3d(0.4, 0.1, 1.5)};
}

TEST(ArmCommandSchedule, TakesEachCommandAtItsTimeInExecutionOrder) {
  ArmCommandSchedule s;
  EXPECT_EQ(s.admit(arm_cmd(1, 120ms)), Admission::held);
  EXPECT_EQ(s.admit(arm_cmd(2, 100ms)), Admission::held);  // newer, but due first
  EXPECT_EQ(s.admit(arm_cmd(3, 140ms)), Admission::held);
  EXPECT_TRUE(s.due(99ms).empty());
  const auto due = s.due(120ms);
  ASSERT_EQ(due.size(), 2u);
  EXPECT_EQ(due[0].sequence, 2u);
  EXPECT_EQ(due[1].sequence, 1u);
  s.pop(due.size());
  EXPECT_EQ(s.held(), 1u);
  EXPECT_EQ(s.due(140ms).front().sequence, 3u);
}

TEST(ArmCommandSchedule, RefusesTheStaleAndBeyondItsLimit) {
  ArmCommandSchedule s;
  ASSERT_EQ(s.admit(arm_cmd(5, 100ms)), Admission::held);
  EXPECT_EQ(s.admit(arm_cmd(5, 100ms)), Admission::stale);
  EXPECT_EQ(s.admit(arm_cmd(4, 90ms)), Admission::stale);
  for (std::uint64_t i = 6; i < 5 + ArmCommandSchedule::queue_limit; ++i) {
    ASSERT_EQ(s.admit(arm_cmd(i, 1s)), Admission::held);
  }
  EXPECT_EQ(s.held(), ArmCommandSchedule::queue_limit);
  EXPECT_EQ(s.admit(arm_cmd(100, 1s)), Admission::queue_full);
  s.reset();  // a new session numbers afresh
  EXPECT_EQ(s.held(), 0u);
  EXPECT_EQ(s.admit(arm_cmd(1, 1s)), Admission::held);
}

TEST(ArmCommandSchedule, AfterAClockStepTheHeldCommandsKeepTheirDelay) {
  ArmCommandSchedule s;
  ASSERT_EQ(s.admit(arm_cmd(1, 1100ms)), Admission::held);
  s.shift(5s);
  EXPECT_TRUE(s.due(6099ms).empty());
  ASSERT_EQ(s.due(6100ms).size(), 1u);
}

}  // namespace
}  // namespace leadtime::agent
