#include "server/experiments/study_states.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "server/experiments/study_error.hpp"
#include "server/experiments/trial_runner.hpp"
#include "tests/support/study_refusal.hpp"

namespace leadtime::server::experiments {
namespace {

using SS = StudySessionState;
using SE = StudySessionEvent;
using TS = TrialState;
using TE = TrialEvent;

// The refusal `move` throws (409).
template <typename State, typename Event>
std::string refused(std::int64_t id, State from, Event event) {
  return study_refusal_of([&] { (void)move(id, from, event); }, StudyError::Kind::conflict);
}

// The table has exactly `moves`, `move` makes each, and refuses every
// other pair of state and event; how many it refuses.
template <typename State, typename Event, std::size_t N>
int expect_exactly(const std::array<Transition<State, Event>, N>& table,
                   const std::vector<std::tuple<State, Event, State>>& moves) {
  EXPECT_EQ(table.size(), moves.size());
  for (const auto& [from, event, to] : moves) {
    EXPECT_EQ(next_state(from, event), to) << name_of(from) << " " << name_of(event);
    EXPECT_EQ(move(7, from, event), to);
  }
  int refusals = 0;
  for (const State from : all_values<State>()) {
    for (const Event event : all_values<Event>()) {
      const bool listed = std::any_of(moves.begin(), moves.end(),
                                      [&](const auto& m) { return std::get<0>(m) == from && std::get<1>(m) == event; });
      if (listed) continue;
      ++refusals;
      EXPECT_FALSE(next_state(from, event).has_value()) << name_of(from) << " " << name_of(event);
      EXPECT_NE(refused(7, from, event), "") << name_of(from) << " " << name_of(event);
    }
  }
  return refusals;
}

TEST(StudySessionStates, EveryMoveOfTheTable) {
  const std::vector<std::tuple<SS, SE, SS>> moves = {
      {SS::scheduled, SE::start, SS::running},    {SS::running, SE::pause, SS::paused},
      {SS::paused, SE::resume, SS::running},      {SS::running, SE::abort, SS::aborted},
      {SS::paused, SE::abort, SS::aborted},       {SS::scheduled, SE::cancel, SS::cancelled},
      {SS::running, SE::complete, SS::completed}, {SS::paused, SE::complete, SS::completed},
      {SS::running, SE::interrupt, SS::paused},
  };
  // Every other pair of state and event is refused: 6 × 7 − 9 of them.
  EXPECT_EQ(expect_exactly(study_session_transitions, moves), 33);
}

TEST(StudySessionStates, RefusalsSayTheStateAndWhichStatesMayMove) {
  // The API's 409 messages (tests/api/schedule.test.mjs).
  const std::vector<std::tuple<std::int64_t, SS, SE, std::string>> cases = {
      {3, SS::scheduled, SE::pause, "study session 3 is scheduled: it cannot pause (only a running one can)"},
      {3, SS::scheduled, SE::resume, "study session 3 is scheduled: it cannot resume (only a paused one can)"},
      {3, SS::aborted, SE::resume, "study session 3 is aborted: it cannot resume (only a paused one can)"},
      {3, SS::scheduled, SE::abort,
       "study session 3 is scheduled: it cannot abort (only a running one or a paused one can)"},
      {12, SS::running, SE::start, "study session 12 is running: it cannot start (only a scheduled one can)"},
      {12, SS::paused, SE::cancel, "study session 12 is paused: it cannot cancel (only a scheduled one can)"},
      {12, SS::cancelled, SE::cancel, "study session 12 is cancelled: it cannot cancel (only a scheduled one can)"},
  };
  for (const auto& [id, from, event, message] : cases) EXPECT_EQ(refused(id, from, event), message);
  EXPECT_EQ(states_leaving_by(SE::complete), (std::vector<SS>{SS::running, SS::paused}));
  EXPECT_EQ(states_leaving_by(SE::interrupt), std::vector<SS>{SS::running});
}

TEST(StudySessionStates, OverAndUnderWay) {
  std::set<SS> over, under_way;
  for (const SS s : all_values<SS>()) {
    if (is_over(s)) over.insert(s);
    if (is_under_way(s)) under_way.insert(s);
  }
  EXPECT_EQ(over, (std::set<SS>{SS::completed, SS::aborted, SS::cancelled}));
  EXPECT_EQ(under_way, (std::set<SS>{SS::running, SS::paused}));
  // No move leaves a state that is over.
  for (const auto& t : study_session_transitions) EXPECT_FALSE(is_over(t.from)) << name_of(t.from);
}

TEST(TrialStates, EveryMoveOfTheTable) {
  const std::vector<std::tuple<TS, TE, TS>> moves = {
      {TS::pending, TE::start, TS::running}, {TS::running, TE::complete, TS::completed},
      {TS::running, TE::miss, TS::redone},   {TS::running, TE::abort, TS::aborted},
      {TS::completed, TE::redo, TS::redone}, {TS::aborted, TE::redo, TS::redone},
  };
  EXPECT_EQ(expect_exactly(trial_transitions, moves), 5 * 5 - 6);
  // A redone trial stays redone: nothing leaves it.
  for (const auto& t : trial_transitions) EXPECT_NE(t.from, TS::redone);
}

TEST(TrialStates, RefusalsSayTheStateAndWhichStatesMayMove) {
  const std::vector<std::tuple<std::int64_t, TS, TE, std::string>> cases = {
      {1, TS::pending, TE::redo, "trial 1 is pending: only a completed or aborted trial can be redone"},
      {1, TS::redone, TE::redo, "trial 1 is redone: only a completed or aborted trial can be redone"},
      {3, TS::running, TE::redo, "trial 3 is running: only a completed or aborted trial can be redone"},
      {4, TS::completed, TE::start, "trial 4 is completed: only a pending trial can be started"},
      {4, TS::pending, TE::complete, "trial 4 is pending: only a running trial can be completed"},
      {5, TS::completed, TE::miss, "trial 5 is completed: only a running trial can be ended as a miss"},
  };
  for (const auto& [id, from, event, message] : cases) EXPECT_EQ(refused(id, from, event), message);
}

TEST(TrialStates, TheRunnersEndOfATrialIsItsMove) {
  using Ended = RunnerActions::Ended;
  EXPECT_EQ((Ended{1, true, "{}", false}.event()), TE::complete);
  EXPECT_EQ((Ended{1, true, "{}", true}.event()), TE::miss);    // redo_missed: kept as redone
  EXPECT_EQ((Ended{1, false, "{}", true}.event()), TE::abort);  // no outcome in time
  EXPECT_EQ(next_state(TS::running, Ended{1, true, "{}", true}.event()), TS::redone);
  EXPECT_EQ(next_state(TS::running, Ended{1, false, "{}", true}.event()), TS::aborted);
}

TEST(StudyStateNames, EachNameOnceAndBothWays) {
  for (const SS s : all_values<SS>()) EXPECT_EQ(from_name<SS>(name_of(s)), s);
  for (const SE e : all_values<SE>()) EXPECT_EQ(from_name<SE>(name_of(e)), e);
  for (const TS s : all_values<TS>()) EXPECT_EQ(from_name<TS>(name_of(s)), s);
  for (const TE e : all_values<TE>()) EXPECT_EQ(from_name<TE>(name_of(e)), e);
  EXPECT_EQ(all_values<SS>().size(), 6u);
  EXPECT_EQ(all_values<TS>().size(), 5u);
  EXPECT_FALSE(from_name<SS>("finished").has_value());
  EXPECT_EQ(from_name<SE>("cancel"), SE::cancel);
  EXPECT_EQ(quoted_names<TS>(), "\"pending\", \"running\", \"completed\", \"aborted\", \"redone\"");
}

}  // namespace
}  // namespace leadtime::server::experiments
