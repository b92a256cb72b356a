#include "server/experiments/schedule.hpp"

#include "server/experiments/latin_square.hpp"

namespace leadtime::server::experiments {
namespace {

std::vector<PlannedTrial> trials_of(const BlockShape& b) {
  std::vector<PlannedTrial> out;
  int number = 0;
  for (int i = 0; i < b.practice_trials; ++i) out.push_back({++number, 0, false});
  for (int set = 1; set <= b.recorded_sets; ++set) {
    for (int i = 0; i < b.trials_per_set; ++i) out.push_back({++number, set, true});
  }
  return out;
}

}  // namespace

int SessionPlan::trials() const noexcept {
  int n = 0;
  for (const auto& b : blocks) n += static_cast<int>(b.trials.size());
  return n;
}

int SessionPlan::recorded_trials() const noexcept {
  int n = 0;
  for (const auto& b : blocks) {
    for (const auto& t : b.trials) n += t.recorded ? 1 : 0;
  }
  return n;
}

SessionPlan plan_session(const Protocol& protocol, std::size_t square_row) {
  SessionPlan plan;
  const std::size_t n = protocol.conditions.size();
  std::vector<std::size_t> order(n);
  if (protocol.counterbalance) {
    plan.square_row = square_row % latin_square_rows(n);
    order = latin_square_row(n, plan.square_row);
  } else {
    for (std::size_t i = 0; i < n; ++i) order[i] = i;
  }
  if (protocol.familiarisation) {
    // Getting acquainted: the first condition's system with the simulated arm (thesis Exp. 3).
    const Condition& first = protocol.conditions[order.front()];
    plan.blocks.push_back({true, "familiarisation", first.system, first.interface, trials_of(*protocol.familiarisation)});
  }
  for (const std::size_t i : order) {
    const Condition& c = protocol.conditions[i];
    plan.order.push_back(c.label());
    plan.blocks.push_back({false, c.label(), c.system, c.interface, trials_of(c.block)});
  }
  return plan;
}

}  // namespace leadtime::server::experiments
