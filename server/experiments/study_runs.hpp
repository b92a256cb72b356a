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
// A catching block's system sets how the session's operator-intent stage
// transforms the arm targets (server/session/assistance.hpp: A, B, C, D), or
// `automatic` (the automatic catcher when the operator gives no target).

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

  StudyRuns(boost::asio::io_context& ioc, StudyRepository& studies, ScheduleRepository& schedule,
            SessionRegistry& sessions, storage::Recorder& recorder, const Clock& clock, RunnerParams params = {});

  // start: run the scheduled study session's trials in the active
  // teleoperation session `session_id`. resume: the same, for a paused one
  // (the session may be left out while its old session is still active).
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
  };

  void tick();
  // One run's inputs for its runner this tick: catching or driving. False
  // when the session has nothing to report yet.
  [[nodiscard]] bool gather(Run& run, Session& session, RunnerInputs& in);
  // The checks and the runner for `study_session_id` on the session named.
  void launch(std::int64_t study_session_id, std::optional<std::int64_t> session_id, bool resuming);
  [[nodiscard]] Run* find(std::int64_t study_session_id) noexcept;
  void drop(std::int64_t study_session_id, const nlohmann::json& final_view);
  // A trial's end is written: counted, and its durable commit asked for.
  void count_ended();

  StudyRepository& studies_;
  ScheduleRepository& schedule_;
  SessionRegistry& sessions_;
  storage::Recorder& recorder_;
  const Clock& clock_;
  RunnerParams params_;
  std::vector<Run> runs_;
  std::uint64_t trials_ended_ = 0;
  // (recorder ticket, trials ended when it was asked for), oldest first.
  mutable std::vector<std::pair<std::uint64_t, std::uint64_t>> durable_tickets_;
  mutable std::uint64_t trials_durable_ = 0;
  PeriodicTimer timer_;
};

}  // namespace leadtime::server::experiments
