#include "server/experiments/trial_runner.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace leadtime::server::experiments {
namespace {

using namespace std::chrono_literals;
using std::chrono::nanoseconds;

// Two blocks: A with one practice trial and a recorded set of two (pause 2 s
// after each set), then automatic with one recorded trial.
std::vector<RunnerBlock> two_blocks() {
  return {RunnerBlock{"A", "A", 2.0, "Rest", {{1, 1, 0, false}, {2, 2, 1, true}, {3, 3, 1, true}}},
          RunnerBlock{"automatic", "automatic", 0.0, "", {{4, 1, 1, true}}}};
}

// A session's side played by the test: the arm at home when `home`, and a
// throw fired and finished `flight` after each request.
struct Site {
  explicit Site(TrialRunner r) : runner(std::move(r)) {}
  TrialRunner runner;
  nanoseconds now{0};
  bool home = true;
  bool catch_all = true;
  std::uint32_t fired = 0, finished = 0;
  nanoseconds throw_done_at{nanoseconds::max()};
  std::vector<std::int64_t> started;
  std::vector<RunnerActions::Ended> ended;
  std::vector<std::string> states;
  bool finished_all = false;
  bool answer_throws = true;
  int operators = 1;  // the gate: an operator connected and ready
  bool ready = true;

  void run(nanoseconds d) {
    for (const nanoseconds end = now + d; now < end; now += 10ms) {
      if (now >= throw_done_at) {
        finished = fired;
        throw_done_at = nanoseconds::max();
      }
      RunnerInputs in;
      in.now = now;
      in.at_home = home;
      in.throws_fired = fired;
      in.last_throw_number = finished;
      in.last_caught = catch_all;
      in.last_closest_m = catch_all ? 0.002 : 0.2;
      in.operators = operators;
      in.operator_ready = ready;
      const RunnerActions a = runner.step(in);
      if (a.started) started.push_back(*a.started);
      if (a.request_throw && answer_throws) {
        ++fired;
        throw_done_at = now + 800ms;
      }
      if (a.ended) {
        ended.push_back(*a.ended);
        if (a.ended->redo) runner.replace_current(100 + a.ended->trial_id);
      }
      if (a.finished) finished_all = true;
      const std::string s = runner.view().state;
      if (states.empty() || states.back() != s) states.push_back(s);
    }
  }
};

TEST(TrialRunner, EachTrialWaitsForHomeThenThrowsAndEndsOnItsOutcomeWithPausesBetweenSets) {
  Site site(TrialRunner(two_blocks(), RunnerParams{}));
  site.home = false;
  site.run(1s);
  EXPECT_TRUE(site.started.empty());  // never at home: nothing starts
  EXPECT_EQ(site.runner.view().state, "home_required");
  EXPECT_EQ(site.runner.view().of, 3);
  site.home = true;
  site.run(30s);
  EXPECT_TRUE(site.finished_all);
  EXPECT_EQ(site.started, (std::vector<std::int64_t>{1, 2, 3, 4}));
  ASSERT_EQ(site.ended.size(), 4u);
  for (const auto& e : site.ended) {
    EXPECT_TRUE(e.completed);
    EXPECT_FALSE(e.redo);
    EXPECT_NE(e.outcome_json.find("\"caught\":true"), std::string::npos) << e.outcome_json;
  }
  EXPECT_NE(site.ended[2].outcome_json.find("\"throw_number\":3"), std::string::npos);
  EXPECT_EQ(site.fired, 4u);
  // home → ready → running, a pause after the practice set and after the recorded set of block A.
  const std::vector<std::string> expected = {"home_required", "ready", "running", "paused", "home_required", "ready",
                                             "running", "home_required", "ready", "running", "paused",
                                             "home_required", "ready", "running", "completed"};
  EXPECT_EQ(site.states, expected);
  EXPECT_EQ(site.runner.view().state, "completed");
}

TEST(TrialRunner, AnExperimentersRedoRunsNextInItsBlockAndOnlyThere) {
  std::vector<RunnerBlock> blocks = two_blocks();
  blocks[0].id = 11;
  blocks[1].id = 12;
  Site site(TrialRunner(std::move(blocks), RunnerParams{}));
  site.run(1s);  // trial 1 under way (0.5 s hold, then its throw in flight)
  ASSERT_EQ(site.started, (std::vector<std::int64_t>{1}));
  EXPECT_FALSE(site.runner.run_next(12, RunnerTrial{50, 1, 1, true})) << "block 12 is not being run";
  // Trial 1 redone while it flies: it ends first, then its redo (row 50), then trial 2.
  EXPECT_TRUE(site.runner.run_next(11, RunnerTrial{50, 1, 0, false}));
  // 1 ends at 1.3 s; 50 runs 1.8–2.6 s; the set's 2 s pause; 2 starts at 5.1 s.
  site.run(4500ms);
  EXPECT_EQ(site.started, (std::vector<std::int64_t>{1, 50, 2}));
  // Between trials (trial 3 waiting for home), a redo goes before the waiting trial.
  site.home = false;
  site.run(1s);
  ASSERT_EQ(site.runner.view().state, "home_required");
  ASSERT_EQ(site.runner.view().number, 3);
  EXPECT_TRUE(site.runner.run_next(11, RunnerTrial{51, 2, 1, true}));
  site.home = true;
  site.run(30s);
  EXPECT_TRUE(site.finished_all);
  EXPECT_EQ(site.started, (std::vector<std::int64_t>{1, 50, 2, 51, 3, 4}));
}

TEST(TrialRunner, LeavingHomeBeforeTheHoldEndsStartsNothing) {
  Site site(TrialRunner(two_blocks(), RunnerParams{}));
  site.run(300ms);  // at home for 0.3 s of the 0.5 s hold
  site.home = false;
  site.run(1s);
  EXPECT_TRUE(site.started.empty());
  site.home = true;
  site.run(510ms);
  EXPECT_EQ(site.started.size(), 1u);
}

// The operator gate, on the virtual clock: 10 s at home with nobody there and
// 10 s with an operator who has not said ready start nothing; "ready" starts
// the first trial after the home hold; the operator leaving mid-trial aborts
// it at once (redone in a new row) and the run waits for an operator again.
TEST(TrialRunnerGate, NoTrialStartsBeforeAnOperatorIsConnectedAndReadyAndOneLeftIsAbortedAndRedone) {
  Site site(TrialRunner(two_blocks(), RunnerParams{500ms, 8s, false}));
  site.operators = 0;
  site.ready = false;
  site.run(10s);
  EXPECT_EQ(site.started.size(), 0u);
  EXPECT_EQ(site.runner.view().state, "waiting_operator");
  site.operators = 1;
  site.run(10s);
  EXPECT_EQ(site.started.size(), 0u);
  EXPECT_EQ(site.runner.view().state, "waiting_ready");
  site.ready = true;
  site.run(490ms);  // the home hold (500 ms) is not over yet
  EXPECT_EQ(site.started.size(), 0u);
  site.run(30ms);
  ASSERT_EQ(site.started.size(), 1u);
  EXPECT_EQ(site.started[0], 1);
  site.run(300ms);  // mid-flight (the throw lands 800 ms after "go")
  site.operators = 0;
  site.ready = false;
  site.run(10ms);  // one step
  ASSERT_EQ(site.ended.size(), 1u);
  EXPECT_EQ(site.ended[0].trial_id, 1);
  EXPECT_FALSE(site.ended[0].completed);
  EXPECT_TRUE(site.ended[0].redo);
  EXPECT_EQ(site.ended[0].event(), TrialEvent::abort);
  EXPECT_EQ(site.ended[0].outcome_json, R"({"aborted":"the operator left"})");
  EXPECT_EQ(site.runner.view().state, "waiting_operator");
  site.run(10s);  // the throw that was under way lands; nothing ends or starts
  EXPECT_EQ(site.started.size(), 1u);
  EXPECT_EQ(site.ended.size(), 1u);
  site.operators = 1;
  site.ready = true;
  site.run(600ms);
  ASSERT_EQ(site.started.size(), 2u);
  EXPECT_EQ(site.started[1], 101);  // the redo's new row
}

// An operator who leaves as the throw's outcome arrives (leadtime-subject
// stops at its last outcome) was there for the whole trial: it completes, and
// the gate holds the next.
TEST(TrialRunnerGate, ATrialWhoseOutcomeCameAsTheOperatorLeftCompletes) {
  Site site(TrialRunner(two_blocks(), RunnerParams{500ms, 8s, false}));
  site.run(520ms);
  ASSERT_EQ(site.started.size(), 1u);
  site.run(site.throw_done_at - site.now);  // up to the step that sees the outcome
  ASSERT_EQ(site.ended.size(), 0u);
  site.operators = 0;
  site.ready = false;
  site.run(10ms);
  ASSERT_EQ(site.ended.size(), 1u);
  EXPECT_TRUE(site.ended[0].completed);
  EXPECT_FALSE(site.ended[0].redo);
  EXPECT_NE(site.ended[0].outcome_json.find("\"caught\":true"), std::string::npos) << site.ended[0].outcome_json;
  site.run(10s);
  EXPECT_EQ(site.started.size(), 1u);
  EXPECT_EQ(site.runner.view().state, "waiting_operator");
}

// A set's pause runs on while the gate is closed, and the view says why nobody rests.
TEST(TrialRunnerGate, ASetsPauseRunsOnButTheViewSaysTheOperatorIsAway) {
  Site site(TrialRunner(two_blocks(), RunnerParams{500ms, 8s, false}));
  site.run(1400ms);  // practice trial 1: go at 0.5 s, its throw ends at 1.3 s; the 2 s pause begins
  ASSERT_EQ(site.ended.size(), 1u);
  EXPECT_EQ(site.runner.view().state, "paused");
  site.operators = 0;
  site.ready = false;
  site.run(10ms);
  EXPECT_EQ(site.runner.view().state, "waiting_operator");
  site.run(3s);
  EXPECT_EQ(site.started.size(), 1u);
  EXPECT_EQ(site.runner.view().state, "waiting_operator");
}

TEST(TrialRunner, AThrowThatNeverComesAbortsTheTrialAndItIsRedone) {
  Site site(TrialRunner(two_blocks(), RunnerParams{500ms, 2s, false}));
  site.answer_throws = false;
  site.run(3100ms);
  ASSERT_EQ(site.ended.size(), 1u);
  EXPECT_FALSE(site.ended[0].completed);
  EXPECT_TRUE(site.ended[0].redo);
  site.answer_throws = true;
  site.run(3s);
  ASSERT_GE(site.started.size(), 2u);
  EXPECT_EQ(site.started[1], 101);  // the redo's new row
}

TEST(TrialRunner, MissedThrowsAreRedoneWhenTheProtocolSaysSo) {
  Site site(TrialRunner({RunnerBlock{"A", "A", 0.0, "", {{1, 1, 1, true}, {2, 2, 1, true}}}}, RunnerParams{500ms, 8s, true}));
  site.catch_all = false;
  site.run(1600ms);
  ASSERT_EQ(site.ended.size(), 1u);
  EXPECT_TRUE(site.ended[0].redo);
  EXPECT_NE(site.ended[0].outcome_json.find("\"caught\":false"), std::string::npos);
  site.catch_all = true;
  site.run(10s);
  EXPECT_EQ(site.started, (std::vector<std::int64_t>{1, 101, 2}));
  EXPECT_TRUE(site.finished_all);
}

TEST(TrialRunner, TheExperimentersPauseHoldsBeforeTheNextTrial) {
  Site site(TrialRunner(two_blocks(), RunnerParams{}));
  site.runner.pause();
  site.run(2s);
  EXPECT_TRUE(site.started.empty());
  EXPECT_EQ(site.runner.view().state, "paused");
  site.runner.resume();
  site.run(600ms);
  EXPECT_EQ(site.started.size(), 1u);
}

TEST(TrialRunner, AResumedSessionStartsAtItsFirstTrialLeft) {
  std::vector<RunnerBlock> blocks = two_blocks();
  blocks[0].trials.clear();  // block A was done before the interruption
  Site site(TrialRunner(blocks, RunnerParams{}));
  EXPECT_EQ(site.runner.block()->system, "automatic");
  site.run(3s);
  EXPECT_EQ(site.started, (std::vector<std::int64_t>{4}));
  EXPECT_TRUE(site.finished_all);
}

}  // namespace
}  // namespace leadtime::server::experiments

namespace leadtime::server::experiments {
namespace {

TEST(TrialRunnerCourse, ACourseRunEndsOnTheMonitorsResultAndIsNeverRedone) {
  TrialRunner runner({RunnerBlock{"forces", "forces", 0.0, "", {{1, 1, 1, true}, {2, 2, 1, true}}}}, RunnerParams{});
  RunnerInputs in;
  in.at_home = true;
  in.operators = 1;
  in.operator_ready = true;
  (void)runner.step(in);  // at the start
  in.now = 600ms;
  const RunnerActions go = runner.step(in);
  ASSERT_TRUE(go.started.has_value());
  EXPECT_EQ(*go.started, 1);
  EXPECT_EQ(runner.view().state, "running");
  in.at_home = false;
  for (int i = 1; i <= 100; ++i) {  // driving: no throw ever finishes, and none ends the run
    in.now = 600ms + i * 50ms;
    EXPECT_FALSE(runner.step(in).ended.has_value());
  }
  in.run_result_json = R"({"completed":false,"reason":"did not cross the finish line within 5 s"})";
  const RunnerActions end = runner.step(in);
  ASSERT_TRUE(end.ended.has_value());
  EXPECT_EQ(end.ended->trial_id, 1);
  EXPECT_TRUE(end.ended->completed);  // the trial happened: an incomplete run is a result
  EXPECT_FALSE(end.ended->redo);
  EXPECT_EQ(end.ended->outcome_json, *in.run_result_json);
  in.run_result_json.reset();
  EXPECT_EQ(runner.view().state, "home_required");
  EXPECT_EQ(runner.view().number, 2);
}

}  // namespace
}  // namespace leadtime::server::experiments

namespace leadtime::server::experiments {
namespace {

TEST(TrialRunnerIntent, AThrowsOutcomeSaysWhetherACatchAttemptWasDetectedAndTheBallsWayLeftThen) {
  TrialRunner runner({RunnerBlock{"B", "B", 0.0, "", {{1, 1, 1, true}, {2, 2, 1, true}}}}, RunnerParams{});
  const auto run_one = [&](std::int64_t start_ns, bool attempt) {
    RunnerInputs in;
    in.now = nanoseconds(start_ns);
    in.at_home = true;
    in.operators = 1;
    in.operator_ready = true;
    (void)runner.step(in);
    in.now += 600ms;
    EXPECT_TRUE(runner.step(in).request_throw);
    in.throws_fired = in.last_throw_number = static_cast<std::uint32_t>(start_ns / 10'000'000'000 + 1);
    in.catch_attempt = attempt;
    in.detection_remaining_m = 2.3456;
    in.detection_remaining_s = 0.41;
    in.now += 1s;
    const RunnerActions a = runner.step(in);
    EXPECT_TRUE(a.ended.has_value());
    return a.ended ? a.ended->outcome_json : std::string();
  };
  EXPECT_EQ(run_one(0, true),
            R"({"caught":false,"closest_m":0.0000,"throw_number":1,"catch_attempt":true,"detection_remaining_m":2.3456,)"
            R"("detection_remaining_s":0.4100})");
  EXPECT_EQ(run_one(10'000'000'000, false), R"({"caught":false,"closest_m":0.0000,"throw_number":2,"catch_attempt":false})");
}

}  // namespace
}  // namespace leadtime::server::experiments
