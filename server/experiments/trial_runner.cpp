#include "server/experiments/trial_runner.hpp"

#include <algorithm>
#include <cstdio>

namespace leadtime::server::experiments {

using std::chrono::nanoseconds;

namespace {

// The throw's outcome, and where the operator-intent stage detected a catch attempt: the ball's remaining way then.
std::string outcome_json(const RunnerInputs& in) {
  char text[256];
  int n = std::snprintf(text, sizeof text, R"({"caught":%s,"closest_m":%.4f,"throw_number":%u,"catch_attempt":%s)",
                        in.last_caught ? "true" : "false", in.last_closest_m,
                        static_cast<unsigned>(in.last_throw_number), in.catch_attempt ? "true" : "false");
  if (in.catch_attempt) {
    n += std::snprintf(text + n, sizeof text - static_cast<std::size_t>(n),
                       R"(,"detection_remaining_m":%.4f,"detection_remaining_s":%.4f)", in.detection_remaining_m,
                       in.detection_remaining_s);
  }
  std::snprintf(text + n, sizeof text - static_cast<std::size_t>(n), "}");
  return text;
}

}  // namespace

TrialRunner::TrialRunner(std::vector<RunnerBlock> blocks, RunnerParams params)
    : blocks_(std::move(blocks)), params_(params) {
  // Blocks with nothing left to run (a session resumed after them) are passed over.
  while (block_ < blocks_.size() && blocks_[block_].trials.empty()) ++block_;
  if (!finished()) block_total_ = blocks_[block_].trials.back().number;
}

void TrialRunner::replace_current(std::int64_t new_trial_id) noexcept {
  if (!finished()) blocks_[block_].trials[trial_].id = new_trial_id;
}

bool TrialRunner::run_next(std::int64_t block_id, const RunnerTrial& t) {
  if (finished() || blocks_[block_].id != block_id) return false;
  auto& trials = blocks_[block_].trials;
  // A trial under way finishes first; one still waiting for home gives way.
  const std::size_t at = phase_ == Phase::running ? trial_ + 1 : trial_;
  trials.insert(trials.begin() + static_cast<std::ptrdiff_t>(at), t);
  return true;
}

void TrialRunner::advance(RunnerActions& out, const RunnerInputs& in) {
  const RunnerTrial done = trial();
  ++trial_;
  if (trial_ >= blocks_[block_].trials.size()) {
    trial_ = 0;
    ++block_;
    while (block_ < blocks_.size() && blocks_[block_].trials.empty()) ++block_;
    if (finished()) {
      out.finished = true;
      return;
    }
    block_total_ = blocks_[block_].trials.back().number;
    out.block_changed = true;
    // Between blocks, as between sets, the operator rests.
    phase_ = blocks_[block_ - 1].pause_s > 0.0 ? Phase::set_pause : Phase::home_required;
    since_ = in.now;
    return;
  }
  const bool set_ends = trial().set_number != done.set_number;
  phase_ = set_ends && blocks_[block_].pause_s > 0.0 ? Phase::set_pause : Phase::home_required;
  since_ = in.now;
}

RunnerActions TrialRunner::step(const RunnerInputs& in) {
  RunnerActions out;
  if (finished()) return out;
  operators_ = in.operators;
  operator_ready_ = in.operator_ready;
  const bool gate_open = in.operators > 0 && in.operator_ready;
  // A trial whose outcome is in ends with it even if the operator left in the same step: they saw it through.
  const bool outcome_in =
      phase_ == Phase::running && (in.run_result_json.has_value() || in.last_throw_number >= expected_throw_);
  if (!gate_open && !outcome_in) {
    // Nobody at the controls: a trial under way ends now and runs again; none starts (a set's pause runs on).
    if (phase_ == Phase::running) {
      out.ended = RunnerActions::Ended{
          trial().id, false,
          in.operators > 0 ? R"({"aborted":"the operator is not ready"})" : R"({"aborted":"the operator left"})", true};
      phase_ = Phase::home_required;
      since_ = in.now;
    } else if (phase_ == Phase::ready) {
      phase_ = Phase::home_required;
    }
    if (phase_ != Phase::set_pause) return out;
  }
  switch (phase_) {
    case Phase::set_pause: {
      const RunnerBlock& previous = blocks_[block_ > 0 && trial_ == 0 ? block_ - 1 : block_];
      if (in.now - since_ >= std::chrono::duration_cast<nanoseconds>(std::chrono::duration<double>(previous.pause_s))) {
        phase_ = Phase::home_required;
      }
      break;
    }
    case Phase::home_required:
      if (paused_) break;
      if (in.at_home) {
        phase_ = Phase::ready;
        since_ = in.now;
      }
      break;
    case Phase::ready:
      if (!in.at_home || paused_) {
        phase_ = Phase::home_required;
        break;
      }
      if (in.now - since_ >= params_.home_hold) {
        phase_ = Phase::running;
        since_ = in.now;
        expected_throw_ = std::max(in.throws_fired, in.last_throw_number) + 1;
        out.started = trial().id;
        out.request_throw = true;
      }
      break;
    case Phase::running:
      if (in.run_result_json) {
        out.ended = RunnerActions::Ended{trial().id, true, *in.run_result_json, false};
        advance(out, in);
      } else if (in.last_throw_number >= expected_throw_) {
        const bool redo = params_.redo_missed && !in.last_caught;
        out.ended = RunnerActions::Ended{trial().id, true, outcome_json(in),
                                         redo};
        if (redo) {
          // The same trial again, in a new row (the caller hands its id to replace_current).
          phase_ = Phase::home_required;
          since_ = in.now;
        } else {
          advance(out, in);
        }
      } else if (in.now - since_ > params_.throw_timeout) {
        out.ended = RunnerActions::Ended{trial().id, false, R"({"aborted":"no throw outcome in time"})", true};
        phase_ = Phase::home_required;
        since_ = in.now;
      }
      break;
  }
  return out;
}

RunnerView TrialRunner::view() const {
  RunnerView v;
  if (finished()) {
    v.state = "completed";
    return v;
  }
  v.number = trial().number;
  v.of = block_total_;
  v.system = blocks_[block_].system;
  v.condition = blocks_[block_].condition;
  // The gate first: a set's pause runs on while it waits, but nobody is there to rest.
  if (operators_ == 0 || !operator_ready_) {
    v.state = operators_ == 0 ? "waiting_operator" : "waiting_ready";
    v.message = operators_ == 0 ? "waiting for the operator to connect" : "waiting for the operator to say ready";
    return v;
  }
  switch (phase_) {
    case Phase::set_pause: {
      v.state = "paused";
      const RunnerBlock& previous = blocks_[block_ > 0 && trial_ == 0 ? block_ - 1 : block_];
      v.message = previous.pause_message.empty() ? "Pause" : previous.pause_message;
      break;
    }
    case Phase::home_required:
      v.state = paused_ ? "paused" : "home_required";
      if (paused_) v.message = "The experimenter paused the session";
      break;
    case Phase::ready: v.state = "ready"; break;
    case Phase::running: v.state = "running"; break;
  }
  return v;
}

}  // namespace leadtime::server::experiments
