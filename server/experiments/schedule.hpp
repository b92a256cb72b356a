#pragma once

// One subject's run of a protocol, planned (docs/protocols.md): the
// conditions in a Latin-square row's order, each a block of its practice
// set and its recorded sets, after the familiarisation block if the
// protocol has one. Pure: the study store writes the plan down.

#include <cstddef>
#include <string>
#include <vector>

#include "server/experiments/protocol.hpp"

namespace leadtime::server::experiments {

struct PlannedTrial {
  int number = 0;      // 1, 2, … within the block
  int set_number = 0;  // 0: practice (unrecorded); 1, 2, …: recorded sets
  bool recorded = false;
};

struct PlannedBlock {
  bool familiarisation = false;
  std::string condition;  // its label
  std::string system;
  std::string interface;
  std::vector<PlannedTrial> trials;
};

struct SessionPlan {
  std::size_t square_row = 0;
  std::vector<std::string> order;  // the conditions' labels, in the order run
  std::vector<PlannedBlock> blocks;
  [[nodiscard]] int trials() const noexcept;
  [[nodiscard]] int recorded_trials() const noexcept;
};

// The plan for the subject given `square_row`; without counterbalancing the
// protocol's own order (and row 0).
[[nodiscard]] SessionPlan plan_session(const Protocol& protocol, std::size_t square_row);

}  // namespace leadtime::server::experiments
