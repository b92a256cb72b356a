#pragma once

// The schedule in the database (migrations/0005_schedule.sql,
// 0008_trial_sessions.sql): a study session is one subject's run of the
// protocol, its conditions in the order of a balanced Latin square row,
// cut into blocks and trials planned when it is scheduled; the
// experimenter's notes. States move only as study_states.hpp's tables
// allow. Trials are never deleted: a redone trial is kept, marked, and a new
// one takes its place.
//
// Takes and returns the structs of study_model.hpp; what conflicts with the
// data or is not there is a StudyError naming it. Runs on the server's io
// thread with its own connection, as StudyRepository does.

#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "server/experiments/protocol.hpp"
#include "server/experiments/study_error.hpp"
#include "server/experiments/study_model.hpp"
#include "server/experiments/study_repository.hpp"
#include "server/experiments/study_states.hpp"
#include "server/experiments/trial_runner.hpp"
#include "server/storage/database.hpp"

namespace leadtime::server::experiments {

// For the trial runner: the session's protocol and its blocks with the
// trials still to run (pending ones), in order.
struct RunPlan {
  Protocol protocol;
  std::vector<RunnerBlock> blocks;
};

// The experimenter's redo before it is written: the new trial in its block.
struct Redo {
  std::int64_t study_session_id = 0;
  std::int64_t block_id = 0;
  RunnerTrial trial;  // the new one
};

struct RedoResult {
  Trial trial;   // the new one, pending
  Trial redone;  // the old one, kept and marked
};

// A run that stopped by itself, for its study session to be paused with why.
struct StoppedRun {
  std::string reason;  // the study session's state_reason, and its note
  // The end of a trial the runner could not write (the database refused it).
  std::optional<RunnerActions::Ended> end;
  // Its running trial is aborted with `reason` and run again (its
  // teleoperation session ended under it).
  bool abort_running = false;
  std::chrono::nanoseconds at{0};  // the server clock's, for the trials' times
};

class ScheduleRepository {
 public:
  // A study session left running by a server that stopped is paused, its
  // running trial aborted with the reason (and a note says so): the trial is
  // run again when the session resumes, unless its protocol's
  // redo_interrupted_trials is false.
  ScheduleRepository(storage::Database& db, StudyRepository& studies);

  // A study session for that subject of the (active) study, its conditions
  // in the order of the balanced Latin square's least-used row (a cancelled
  // session gave its row back), its blocks and trials planned. One study
  // session per subject at a time.
  [[nodiscard]] StudySession schedule_session(std::int64_t study_id, std::int64_t subject_id);
  [[nodiscard]] std::vector<StudySession> study_sessions(std::int64_t study_id);
  // Its state, order and every block with its trials' progress.
  [[nodiscard]] StudySession study_session(std::int64_t id);
  // Not found: refused; else nothing.
  void require_study_session(std::int64_t id);
  // Its state and, while paused by a stopped run, why (state_reason); a
  // stopped run whose pause is not yet written shows paused all the same.
  // The move the table has for the session's state, or refused (conflict).
  // start stamps started_at; a move to a state that is over stamps ended_at;
  // abort aborts a running trial with it; cancel gives the square's row back;
  // complete is refused while a trial is still to run (pending or running),
  // so no completed study session misses a planned trial. What a stopped run
  // left unwritten is written first, or the move is refused (unavailable).
  [[nodiscard]] StudySession change_state(std::int64_t id, StudySessionEvent event);
  // Its last trial ended: completed, when its state allows (else left as it
  // is). False when trials are still to run: the runner runs them first.
  [[nodiscard]] bool complete_session(std::int64_t study_session_id);
  // The study session's trials still to run: pending or running.
  [[nodiscard]] std::int64_t trials_to_run(std::int64_t study_session_id);
  // Pauses a study session whose run stopped by itself, with the reason,
  // and writes the stop's trial end or aborts its running trial. If the
  // database refuses the writes they are kept, the session shown paused,
  // and write_stopped() writes them once it takes writes again. Either
  // returns how many trial ends it wrote.
  [[nodiscard]] std::uint64_t stop_run(std::int64_t study_session_id, StoppedRun stop);
  // What the stopped run of `id` left unwritten, written now, or refused
  // (unavailable) naming the database's error and `event`.
  void require_written(std::int64_t id, StudySessionEvent event);
  // Writes what stopped runs left unwritten; how many trial ends it wrote.
  [[nodiscard]] std::uint64_t write_stopped();
  [[nodiscard]] bool has_unwritten() const noexcept { return !unwritten_.empty(); }
  // Its running trials aborted with `reason` (their outcome {"aborted":
  // reason}, ended at `at` when known) and, with `redo`, a new pending trial
  // in the place of each; how many.
  std::int64_t abort_running_trials(std::int64_t study_session_id, const std::string& reason, bool redo,
                                    std::optional<std::chrono::nanoseconds> at);
  // The teleoperation session it runs in now.
  void bind_session(std::int64_t study_session_id, std::int64_t session_id);

  // A trial named must be one of the study session's (bad request).
  [[nodiscard]] Note add_note(std::int64_t study_session_id, const NewNote& note);
  [[nodiscard]] std::vector<Note> notes(std::int64_t study_session_id);

  [[nodiscard]] Trial trial(std::int64_t id);
  // Every trial of the study's sessions, in the order run (session, block, number).
  [[nodiscard]] std::vector<StudyTrial> study_trials(std::int64_t study_id);

  [[nodiscard]] RunPlan run_plan(std::int64_t study_session_id);
  // The runner's moves, at the server clock's `at`: its go (in the
  // teleoperation session its study session runs in now), and its end. A
  // redo adds the same trial again as a new pending row (the old one kept,
  // marked) and returns its id. A move the trial's state does not allow is
  // refused (conflict) and writes nothing.
  void trial_started(std::int64_t trial_id, std::chrono::nanoseconds at);
  [[nodiscard]] std::optional<std::int64_t> trial_ended(std::int64_t trial_id, const RunnerActions::Ended& end,
                                                        std::chrono::nanoseconds at);

  // The experimenter's redo: a trial that has ended, of a study session
  // under way, is marked redone and a new pending trial takes its place
  // (redo_of names the old one). `check` sees the new trial before anything
  // is written and may refuse it with a StudyError.
  [[nodiscard]] RedoResult redo_trial(std::int64_t trial_id, const std::function<void(const Redo&)>& check);

 private:
  void recover_interrupted();
  // One stop's writes, in one transaction; throws what the database says.
  // True when it wrote the stop's trial end.
  [[nodiscard]] bool write_stop(std::int64_t study_session_id, const StoppedRun& stop);
  void write_state(std::int64_t id, StudySessionEvent event, StudySessionState to, const std::string& reason);
  // trial_ended's writes, inside the caller's transaction.
  [[nodiscard]] std::optional<std::int64_t> write_trial_end(std::int64_t trial_id, const RunnerActions::Ended& end,
                                                            std::chrono::nanoseconds at);
  [[nodiscard]] TrialState trial_state(std::int64_t trial_id);
  // A new pending trial in the place of `trial_id`; its id.
  [[nodiscard]] std::int64_t insert_replacement(std::int64_t trial_id);

  storage::Database& db_;
  StudyRepository& studies_;
  // Stopped runs whose writes the database refused, by study session.
  std::map<std::int64_t, StoppedRun> unwritten_;
};

}  // namespace leadtime::server::experiments
