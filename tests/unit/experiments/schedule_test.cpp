#include "server/experiments/schedule.hpp"

#include <gtest/gtest.h>

#include <set>
#include <string>

namespace leadtime::server::experiments {
namespace {

const std::string templates = LEADTIME_PROTOCOLS_DIR;

TEST(SessionPlan, ExperimentThreeIsTwentyToGetAcquaintedThenTwelvePlusThreeTimesTwelvePerSystem) {
  const Protocol p = load_protocol(templates + "/experiment-3.json");
  const SessionPlan plan = plan_session(p, 0);
  ASSERT_EQ(plan.blocks.size(), 4u);
  EXPECT_TRUE(plan.blocks[0].familiarisation);
  EXPECT_EQ(plan.blocks[0].trials.size(), 20u);
  for (const auto& t : plan.blocks[0].trials) EXPECT_FALSE(t.recorded);
  EXPECT_EQ(plan.order, (std::vector<std::string>{"A", "B", "C"}));  // row 0 of the square
  for (std::size_t i = 1; i < 4; ++i) {
    const auto& trials = plan.blocks[i].trials;
    ASSERT_EQ(trials.size(), 48u);
    for (int k = 0; k < 12; ++k) EXPECT_EQ(trials[k].set_number, 0);
    EXPECT_EQ(trials[12].set_number, 1);
    EXPECT_EQ(trials[47].set_number, 3);
    EXPECT_EQ(trials[47].number, 48);
    EXPECT_TRUE(trials[47].recorded);
  }
  EXPECT_EQ(plan.trials(), p.trials_per_subject());
  EXPECT_EQ(plan.recorded_trials(), 108);
}

TEST(SessionPlan, SixSubjectsOfThreeSystemsGetTheSixOrders) {
  const Protocol p = load_protocol(templates + "/experiment-3.json");
  std::set<std::vector<std::string>> orders;
  for (std::size_t row = 0; row < 6; ++row) orders.insert(plan_session(p, row).order);
  EXPECT_EQ(orders.size(), 6u);
  // The familiarisation block uses the subject's first system.
  const SessionPlan second = plan_session(p, 1);
  EXPECT_EQ(second.blocks[0].system, second.order[0]);
}

TEST(SessionPlan, WithoutCounterbalancingTheProtocolsOrderStands) {
  const Protocol p = load_protocol(templates + "/experiment-1.json");
  const SessionPlan plan = plan_session(p, 5);
  EXPECT_EQ(plan.square_row, 0u);
  ASSERT_EQ(plan.blocks.size(), 1u);
  EXPECT_EQ(plan.recorded_trials(), 105);
  EXPECT_EQ(plan.blocks[0].trials[21].set_number, 2);
}

}  // namespace
}  // namespace leadtime::server::experiments
