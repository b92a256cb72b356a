#pragma once

// The study sessions running now, each driving its trials in a live
// teleoperation session through a TrialRunner (trial_runner.hpp), on the
// server's io thread at 20 Hz: it reads what the catching site reports (the
// arm at home, throws fired, the newest outcome), asks for throws, writes
// every trial's start and end down as it happens, sets how the arm is
// driven for the block's system, and puts the trial row in the state frames
// the operator's console shows.
//
// A run stops by itself, its study session paused with the reason
// (ScheduleRepository::stop_run), when its teleoperation session ends (the
// trial it cut is aborted and run again on resume) or when the database
// refuses a write (a full disk: what was not written is written, and the
// session can be resumed, once the database takes writes again).
//
// A trial's end is durable: its row is committed on the schedule's connection,
// then the recorder is asked for a durable commit (recorder.hpp), which
// syncs the WAL holding that row together with every sample the session
// queued before it; the io thread never waits on the disk for it.
//
// A driving study runs in a session in a room with a course (the server's
// map must be the protocol's course map): before each run the robot must
// stand stopped at the course's start, then "go" starts the run, which a
// CourseMonitor follows through every pose the site reports until the
// robot crosses the finish line (course_monitor.hpp); the block's system
// turns the obstacle force on ("forces") or off ("no_forces").
//
// No trial starts until the live session has an operator (a console with the
// join token, a haptic bridge) who said "ready" (or the experimenter's go);
// when the last operator leaves, the trial under way is aborted and redone
// and the run waits (TrialRunner's gate).
//
// Started without a session, a study session makes its live session itself,
// with the protocol's τv and link emulation, and ends it on abort or
// completion, so the agent is free for the next subject at once; a session
// given to it must already run at the protocol's τv, and is left to its
// maker when the study is done with it.
//
// A catching block's system sets how the session's operator-intent stage
// transforms the arm targets (server/session/assistance.hpp: A, B, C, D), or
// `automatic` (the automatic catcher when the operator gives no target).

#include <algorithm>
#include <boost/asio/io_context.hpp>
#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

#include "server/experiments/course_monitor.hpp"
#include "server/experiments/schedule_repository.hpp"
#include "server/experiments/study_model.hpp"
#include "server/experiments/study_repository.hpp"
#include "server/experiments/trial_runner.hpp"
#include "shared/core/clock.hpp"
#include "shared/core/endpoint.hpp"
#include "shared/core/periodic_timer.hpp"

namespace leadtime::storage {
class Recorder;
}  // namespace leadtime::storage

namespace leadtime::server {
class SessionRegistry;
class Session;
}  // namespace leadtime::server

namespace leadtime::server::experiments {

class StudyRuns {
 public:
  static constexpr double tick_rate_hz = 20.0;

  // `agent`: where the sessions a study start makes drive (the server's --agent).
  StudyRuns(boost::asio::io_context& ioc, StudyRepository& studies, ScheduleRepository& schedule,
            SessionRegistry& sessions, storage::Recorder& recorder, const Clock& clock, Endpoint agent,
            RunnerParams params = {});

  // start: run the scheduled study session's trials in the active
  // teleoperation session `session_id`, or without one in a session made now
  // with the protocol's τv and link emulation. resume: the same, for a paused
  // one (left out: its old session while that is still active, else a new one).
  // Each moves the state as study_states.hpp's table allows. Throws
  // StudyError naming what is wrong.
  [[nodiscard]] StudySession start(std::int64_t study_session_id, std::optional<std::int64_t> session_id);
  [[nodiscard]] StudySession resume(std::int64_t study_session_id, std::optional<std::int64_t> session_id);
  [[nodiscard]] StudySession pause(std::int64_t study_session_id);
  // The experimenter's redo of trial `trial_id` (ScheduleRepository::redo_trial);
  // in a session running now, only a trial of the block being run, which
  // then runs next.
  [[nodiscard]] RedoResult redo(std::int64_t trial_id);
  // Why redo() refuses a trial of block `block_id` while its study session
  // runs here now (only the block being run), or nothing; the schedule's
  // own rule (redo_refusal, study_states.hpp) comes first.
  [[nodiscard]] std::optional<std::string> redo_refusal_in_run(std::int64_t trial_id, std::int64_t study_session_id,
                                                               std::int64_t block_id);
  [[nodiscard]] StudySession abort(std::int64_t study_session_id);
  // The experimenter's go on the subject's behalf: the operator is ready.
  // Refused (conflict) when the study session does not run or nobody operates its session.
  [[nodiscard]] StudySession go(std::int64_t study_session_id);
  // {"connected", "ready"} of a running study session's operator; null when it does not run.
  [[nodiscard]] nlohmann::json operator_json(std::int64_t study_session_id);
  // Whether a study start made live session `session_id` (and ends it).
  [[nodiscard]] bool made_session(std::int64_t session_id) const noexcept {
    return std::ranges::find(made_sessions_, session_id) != made_sessions_.end();
  }
  [[nodiscard]] std::size_t running() const noexcept { return runs_.size(); }
  // Trials ended, and of those how many the recorder has confirmed on disk.
  [[nodiscard]] std::uint64_t trials_ended() const noexcept { return trials_ended_; }
  [[nodiscard]] std::uint64_t trials_durable() const;

 private:
  struct Run {
    std::int64_t study_session_id = 0;
    std::weak_ptr<Session> session;
    std::unique_ptr<TrialRunner> runner;
    RunnerParams params;  // the runner's, for a new plan
    std::string system;   // the block whose arm policy is set
    // The subject's code and personal stereo settings, for the console
    // (state.trial.subject, docs/console-frames.md).
    nlohmann::json subject = nullptr;
    // A driving study: the course's runs, and the newest pose seen.
    std::unique_ptr<CourseMonitor> course;
    std::optional<CoursePose> last_pose;
    bool informed = true;  // the protocol's instruction: what the subject may learn of the takeover
    // The protocol's display block and instructions, for the subject's
    // console (state.trial.display and .instructions).
    nlohmann::json display = nlohmann::json::object();
  };

  void tick();
  // One run's inputs for its runner this tick: catching or driving. False
  // when the session has nothing to report yet.
  [[nodiscard]] bool gather(Run& run, Session& session, RunnerInputs& in);
  // The checks and the runner for `study_session_id` on the session named.
  void launch(std::int64_t study_session_id, std::optional<std::int64_t> session_id, bool resuming);
  [[nodiscard]] Run* find(std::int64_t study_session_id) noexcept;
  // The live session for `id`'s run: the one named (at the protocol's τv), else one made now.
  [[nodiscard]] std::shared_ptr<Session> session_for(std::int64_t id, std::optional<std::int64_t> session_id,
                                                     const Protocol& protocol);
  // The run leaves its session: `end` (abort, completion) ends a session the study made; one given
  // to it is released, its consoles told `final_view`.
  void drop(std::int64_t study_session_id, const nlohmann::json& final_view, bool end);
  // A trial's end is written: counted, and its durable commit asked for.
  void count_ended();

  StudyRepository& studies_;
  ScheduleRepository& schedule_;
  SessionRegistry& sessions_;
  storage::Recorder& recorder_;
  const Clock& clock_;
  Endpoint agent_;
  RunnerParams params_;
  std::vector<std::int64_t> made_sessions_;  // live sessions a study start made
  std::vector<Run> runs_;
  std::uint64_t trials_ended_ = 0;
  // (recorder ticket, trials ended when it was asked for), oldest first.
  mutable std::vector<std::pair<std::uint64_t, std::uint64_t>> durable_tickets_;
  mutable std::uint64_t trials_durable_ = 0;
  PeriodicTimer timer_;
};

}  // namespace leadtime::server::experiments
