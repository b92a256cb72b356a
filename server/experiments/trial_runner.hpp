#pragma once

// Runs a study session's trials one after another (docs/protocols.md;
// thesis §4.6: "a home position that the end-effector must be brought to
// before each throw"): for each trial the robot must first be at its home
// position for a moment, then the trial goes — a throw is asked for — and
// it ends when that throw's outcome arrives. A driving course's run goes the
// same way: the robot stopped at the course's start is "at home", "go"
// starts the run (there is no throw to ask for), and the run ends with the
// result the course monitor (course_monitor.hpp) gives. After each set the operator
// gets the protocol's pause; the experimenter may pause between trials at
// any time. No trial starts while nobody operates the session or the operator
// has not said "ready" (the gate); a trial under way when the last operator
// leaves is aborted at once and redone, and the run waits for an operator.
// A trial whose throw never comes is aborted and redone; with `redo_missed`
// (Experiment 1) a missed throw is redone too. The old trial is kept, marked.
//
// Pure and on an injected time: the caller feeds it what the session
// measures and carries out what it asks (ask for a throw, write the trial
// down, show the trial state).

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "server/experiments/study_states.hpp"

namespace leadtime::server::experiments {

struct RunnerTrial {
  std::int64_t id = 0;
  int number = 0;
  int set_number = 0;  // 0: practice
  bool recorded = false;
};

struct RunnerBlock {
  std::string condition;
  std::string system;
  double pause_s = 0.0;
  std::string pause_message;
  std::vector<RunnerTrial> trials;  // those still to run, in order
  std::int64_t id = 0;               // its row in blocks
};

struct RunnerParams {
  std::chrono::nanoseconds home_hold{std::chrono::milliseconds(500)};  // at home this long before "go"
  std::chrono::nanoseconds throw_timeout{std::chrono::seconds(8)};     // from "go" to the outcome (a course run: its result)
  bool redo_missed = false;
};

// What the session measures, each tick.
struct RunnerInputs {
  std::chrono::nanoseconds now{0};
  bool at_home = false;
  std::uint32_t throws_fired = 0;
  std::uint32_t last_throw_number = 0;  // newest finished throw (0: none)
  bool last_caught = false;
  double last_closest_m = 0.0;
  // The operator-intent stage's detected catch attempt for the newest throw, if any.
  bool catch_attempt = false;
  double detection_remaining_m = 0.0;
  double detection_remaining_s = 0.0;
  // A driving course: the run's result once it is over (its outcome JSON).
  std::optional<std::string> run_result_json;
  // The gate: operators connected (consoles with the join token, a haptic
  // bridge) and whether one said "ready". Closed unless the caller opens it.
  int operators = 0;
  bool operator_ready = false;
};

// What a tick asks of the caller.
struct RunnerActions {
  std::optional<std::int64_t> started;  // this trial runs now: write it down
  bool request_throw = false;  // a catching trial's go (a course run's go needs nothing asked)
  struct Ended {
    std::int64_t trial_id = 0;
    bool completed = false;  // false: aborted (no outcome in time)
    std::string outcome_json;
    bool redo = false;       // run it again: a new trial in its place
    // The trial's move (study_states.hpp): completed; a completed one run
    // again is a miss, kept as redone; one without an outcome is aborted.
    [[nodiscard]] TrialEvent event() const noexcept {
      return !completed ? TrialEvent::abort : redo ? TrialEvent::miss : TrialEvent::complete;
    }
  };
  std::optional<Ended> ended;
  bool block_changed = false;  // a new block (system) begins
  bool finished = false;       // the last trial is done
};

// The trial row of the console's state frame (docs/console-frames.md).
struct RunnerView {
  // waiting_operator, waiting_ready, home_required, ready, running, paused, completed
  std::string state = "idle";
  int number = 0;              // the current trial within its block
  int of = 0;
  std::string message;
  std::string system;
  std::string condition;
};

class TrialRunner {
 public:
  TrialRunner(std::vector<RunnerBlock> blocks, RunnerParams params);

  [[nodiscard]] RunnerActions step(const RunnerInputs& in);
  // The experimenter's pause takes effect between trials; resume lifts it.
  void pause() noexcept { paused_ = true; }
  void resume() noexcept { paused_ = false; }

  [[nodiscard]] RunnerView view() const;
  [[nodiscard]] bool finished() const noexcept { return block_ >= blocks_.size(); }
  // The block being run (the first before any step), or null when finished.
  [[nodiscard]] const RunnerBlock* block() const noexcept { return finished() ? nullptr : &blocks_[block_]; }
  // A trial redone gets its new row's id here before the next step.
  void replace_current(std::int64_t new_trial_id) noexcept;
  // The experimenter's redo of a trial of the current block: it runs next
  // (after the trial now running, if one is). False when `block_id` is not
  // the block being run.
  [[nodiscard]] bool run_next(std::int64_t block_id, const RunnerTrial& trial);

 private:
  enum class Phase : std::uint8_t { home_required, ready, running, set_pause };

  [[nodiscard]] const RunnerTrial& trial() const noexcept { return blocks_[block_].trials[trial_]; }
  void advance(RunnerActions& out, const RunnerInputs& in);

  std::vector<RunnerBlock> blocks_;
  RunnerParams params_;
  std::size_t block_ = 0;
  std::size_t trial_ = 0;
  int block_total_ = 0;
  Phase phase_ = Phase::home_required;
  std::chrono::nanoseconds since_{0};
  std::uint32_t expected_throw_ = 0;
  bool paused_ = false;
  // The gate as the last step saw it, for the view.
  int operators_ = 0;
  bool operator_ready_ = false;
};

}  // namespace leadtime::server::experiments
