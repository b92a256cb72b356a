#include "server/experiments/schedule_repository.hpp"

#include <gtest/gtest.h>

#include <memory>
#include <set>

#include "server/storage/migrations.hpp"
#include "shared/core/error.hpp"
#include "tests/support/study_refusal.hpp"

namespace leadtime::server::experiments {
namespace {

using std::chrono::nanoseconds;

class ScheduleRepositoryTest : public ::testing::Test {
 protected:
  void SetUp() override {
    (void)storage::apply_migrations(db_, LEADTIME_MIGRATIONS_DIR);
    schedule_ = std::make_unique<ScheduleRepository>(db_, studies_);
    db_.exec(
        "INSERT INTO sessions(id, name, kind, agent, status, virtual_delay_ms) "
        "VALUES (5, 'live', 'catching', '127.0.0.1:7100', 'active', 100)");
  }

  // A study of `protocol` with `subjects` subjects S01, S02, …; its id.
  std::int64_t study_with(const std::string& protocol, int subjects) {
    const Study s =
        studies_.create_study(NewStudy{"study " + std::to_string(++made_), *studies_.find_protocol(protocol), 11});
    for (int i = 1; i <= subjects; ++i)
      (void)studies_.create_subject(s.id, "S0" + std::to_string(i), {}, "experimenter");
    return s.id;
  }

  // A study session of experiment-4 started, its first trial running since 1 s.
  struct Running {
    std::int64_t id = 0;
    RunnerTrial trial;
  };
  Running first_trial_running() {
    const std::int64_t id = schedule_->schedule_session(study_with("experiment-4", 1), 1).id;
    (void)schedule_->change_state(id, StudySessionEvent::start);
    const RunnerTrial first = schedule_->run_plan(id).blocks.front().trials.front();
    schedule_->trial_started(first.id, nanoseconds(1'000'000'000));
    return {id, first};
  }

  [[nodiscard]] std::int64_t count(const std::string& sql) {
    storage::Statement q(db_, sql);
    return q.step() ? q.column_int(0) : -1;
  }

  storage::Database db_{":memory:"};
  StudyRepository studies_{db_, load_protocol_directory(LEADTIME_PROTOCOLS_DIR)};
  std::unique_ptr<ScheduleRepository> schedule_;
  int made_ = 0;
};

TEST_F(ScheduleRepositoryTest, SixSubjectsOfExperiment3GetTheSixOrdersAndACancelledRowIsGivenAgain) {
  const std::int64_t study = study_with("experiment-3", 7);
  std::set<std::vector<std::string>> orders;
  std::vector<StudySession> made;
  for (std::int64_t subject = 1; subject <= 6; ++subject) {
    const StudySession s = schedule_->schedule_session(study, subject);
    EXPECT_EQ(s.state, StudySessionState::scheduled);
    ASSERT_EQ(s.blocks.size(), 4u);
    EXPECT_EQ(s.blocks[0].kind, BlockKind::familiarisation);
    EXPECT_EQ(s.blocks[0].trials, 20);
    for (int b = 1; b < 4; ++b) {
      EXPECT_EQ(s.blocks[b].trials, 48);
      EXPECT_EQ(s.blocks[b].recorded_trials, 36);
    }
    EXPECT_EQ(s.progress().trials, 164);
    EXPECT_EQ(s.progress().completed, 0);
    EXPECT_FALSE(s.started_at.has_value());
    EXPECT_EQ(s.seed, (11 * 1000003 + subject) & 0x7fffffff);
    orders.insert(s.condition_order);
    made.push_back(s);
  }
  EXPECT_EQ(orders.size(), 6u);
  EXPECT_EQ(count("SELECT COUNT(*) FROM trials"), 6 * 164);
  EXPECT_EQ(study_refusal_of([&] { (void)schedule_->schedule_session(study, 1); }, StudyError::Kind::conflict),
            "subject 1 has study session 1 scheduled already: finish, abort or cancel it first");
  const StudySession cancelled = schedule_->change_state(made[2].id, StudySessionEvent::cancel);
  EXPECT_EQ(cancelled.state, StudySessionState::cancelled);
  EXPECT_FALSE(cancelled.started_at.has_value());
  EXPECT_TRUE(cancelled.ended_at.has_value());
  const StudySession seventh = schedule_->schedule_session(study, 7);
  EXPECT_EQ(seventh.square_row, made[2].square_row);
  EXPECT_EQ(seventh.condition_order, made[2].condition_order);
  ASSERT_EQ(schedule_->study_sessions(study).size(), 7u);

  const std::int64_t other = study_with("experiment-4", 1);
  EXPECT_EQ(study_refusal_of([&] { (void)schedule_->schedule_session(study, 8); }, StudyError::Kind::bad_request),
            "field 'subject_id' 8 is a subject of study 2, not 1");
  EXPECT_EQ(study_refusal_of([&] { (void)schedule_->schedule_session(other, 99); }, StudyError::Kind::not_found),
            "no subject 99");
}

TEST_F(ScheduleRepositoryTest, AStudySessionMovesOnlyAsItsTableAllows) {
  const std::int64_t study = study_with("experiment-4", 1);
  const std::int64_t id = schedule_->schedule_session(study, 1).id;
  EXPECT_EQ(study_refusal_of([&] { (void)schedule_->change_state(id, StudySessionEvent::pause); },
                             StudyError::Kind::conflict),
            "study session 1 is scheduled: it cannot pause (only a running one can)");
  const StudySession running = schedule_->change_state(id, StudySessionEvent::start);
  EXPECT_EQ(running.state, StudySessionState::running);
  EXPECT_TRUE(running.started_at.has_value());
  EXPECT_FALSE(running.ended_at.has_value());
  schedule_->bind_session(id, 5);
  EXPECT_EQ(schedule_->change_state(id, StudySessionEvent::pause).state, StudySessionState::paused);
  EXPECT_EQ(schedule_->change_state(id, StudySessionEvent::resume).state, StudySessionState::running);
  EXPECT_EQ(study_refusal_of([&] { (void)schedule_->change_state(id, StudySessionEvent::cancel); },
                             StudyError::Kind::conflict),
            "study session 1 is running: it cannot cancel (only a scheduled one can)");
  // Abort takes the running trial with it; the pending ones stay.
  const RunPlan plan = schedule_->run_plan(id);
  const std::int64_t first = plan.blocks.front().trials.front().id;
  schedule_->trial_started(first, nanoseconds(1'000'000'000));
  const StudySession aborted = schedule_->change_state(id, StudySessionEvent::abort);
  EXPECT_EQ(aborted.state, StudySessionState::aborted);
  EXPECT_TRUE(aborted.ended_at.has_value());
  EXPECT_EQ(schedule_->trial(first).state, TrialState::aborted);
  EXPECT_EQ(count("SELECT COUNT(*) FROM trials WHERE state = 'pending'"), plan.protocol.trials_per_subject() - 1);
  // Over: completing it changes nothing.
  EXPECT_TRUE(schedule_->complete_session(id));
  EXPECT_EQ(schedule_->study_session(id).state, StudySessionState::aborted);
  EXPECT_EQ(study_refusal_of([&] { (void)schedule_->study_session(42); }, StudyError::Kind::not_found),
            "no study session 42");
}

TEST_F(ScheduleRepositoryTest, TheRunnersMovesWriteATrialAndARefusedOneWritesNothing) {
  const std::int64_t study = study_with("experiment-4", 1);
  const std::int64_t id = schedule_->schedule_session(study, 1).id;
  (void)schedule_->change_state(id, StudySessionEvent::start);
  schedule_->bind_session(id, 5);
  RunPlan plan = schedule_->run_plan(id);
  ASSERT_EQ(plan.blocks.size(), 3u);  // familiarisation, A, C
  const auto& trials = plan.blocks.front().trials;
  ASSERT_GE(trials.size(), 3u);
  EXPECT_EQ(trials[0].number, 1);

  schedule_->trial_started(trials[0].id, nanoseconds(2'000'000'000));
  Trial t = schedule_->trial(trials[0].id);
  EXPECT_EQ(t.state, TrialState::running);
  EXPECT_EQ(t.started_at, nanoseconds(2'000'000'000));
  EXPECT_EQ(t.session_id, 5);
  const auto none = schedule_->trial_ended(
      trials[0].id, RunnerActions::Ended{trials[0].id, true, R"({"caught":true})", false}, nanoseconds(4'500'000'000));
  EXPECT_FALSE(none.has_value());
  t = schedule_->trial(trials[0].id);
  EXPECT_EQ(t.state, TrialState::completed);
  EXPECT_EQ(*t.ended_at - *t.started_at, nanoseconds(2'500'000'000));
  EXPECT_EQ(t.outcome_json, R"({"caught":true})");
  // A second go of a completed trial is not in the table: refused, nothing written.
  EXPECT_EQ(
      study_refusal_of([&] { schedule_->trial_started(trials[0].id, nanoseconds(9)); }, StudyError::Kind::conflict),
      "trial " + std::to_string(trials[0].id) + " is completed: only a pending trial can be started");
  EXPECT_EQ(schedule_->trial(trials[0].id).started_at, nanoseconds(2'000'000'000));

  // A miss the protocol redoes: kept as redone, the same trial again as a new pending row.
  schedule_->trial_started(trials[1].id, nanoseconds(5'000'000'000));
  const auto again = schedule_->trial_ended(trials[1].id, RunnerActions::Ended{trials[1].id, true, "{}", true},
                                            nanoseconds(6'000'000'000));
  ASSERT_TRUE(again.has_value());
  EXPECT_EQ(schedule_->trial(trials[1].id).state, TrialState::redone);
  EXPECT_EQ(schedule_->trial(trials[1].id).redone_by, *again);
  const Trial replacement = schedule_->trial(*again);
  EXPECT_EQ(replacement.state, TrialState::pending);
  EXPECT_EQ(replacement.redo_of, trials[1].id);
  EXPECT_EQ(replacement.number, trials[1].number);
  // No outcome in time: aborted, and run again too.
  schedule_->trial_started(*again, nanoseconds(7'000'000'000));
  const auto third = schedule_->trial_ended(*again, RunnerActions::Ended{*again, false, R"({"aborted":"x"})", true},
                                            nanoseconds(8'000'000'000));
  ASSERT_TRUE(third.has_value());
  EXPECT_EQ(schedule_->trial(*again).state, TrialState::aborted);
  // The plan now runs the replacement of the replacement, and the trials not yet run.
  plan = schedule_->run_plan(id);
  EXPECT_EQ(plan.blocks.front().trials.front().id, *third);
  EXPECT_EQ(plan.blocks.front().trials.size(), trials.size() - 1);

  // The study's trial table: in the order run, each replaced one naming its replacement.
  const auto listed = schedule_->study_trials(study);
  EXPECT_EQ(static_cast<int>(listed.size()), plan.protocol.trials_per_subject() + 2);
  std::vector<std::pair<int, TrialState>> head;
  for (std::size_t i = 0; i < 4; ++i) head.emplace_back(listed[i].trial.number, listed[i].trial.state);
  EXPECT_EQ(
      head,
      (std::vector<std::pair<int, TrialState>>{
          {1, TrialState::completed}, {2, TrialState::redone}, {2, TrialState::aborted}, {2, TrialState::pending}}));
  EXPECT_EQ(listed[1].trial.redone_by, *again);
  EXPECT_EQ(listed[2].trial.redone_by, *third);
  EXPECT_FALSE(listed[3].trial.redone_by.has_value());
  EXPECT_EQ(listed[0].subject_code, "S01");
  EXPECT_EQ(listed[0].block_position, 0);
  EXPECT_EQ(listed[0].interface, "display");
}

TEST_F(ScheduleRepositoryTest, TheExperimentersRedoNeedsAnEndedTrialOfASessionUnderWay) {
  const std::int64_t study = study_with("experiment-4", 1);
  const std::int64_t id = schedule_->schedule_session(study, 1).id;
  const std::int64_t first = schedule_->run_plan(id).blocks.front().trials.front().id;
  const auto nothing = [](const Redo&) {};
  EXPECT_EQ(study_refusal_of([&] { (void)schedule_->redo_trial(first, nothing); }, StudyError::Kind::conflict),
            "trial 1 is pending: only a completed or aborted trial can be redone");
  (void)schedule_->change_state(id, StudySessionEvent::start);
  schedule_->trial_started(first, nanoseconds(1'000'000'000));
  (void)schedule_->trial_ended(first, RunnerActions::Ended{first, true, "{}", false}, nanoseconds(2'000'000'000));
  const std::int64_t before = count("SELECT COUNT(*) FROM trials");
  // A refusal of the check writes nothing.
  EXPECT_EQ(study_refusal_of(
                [&] {
                  (void)schedule_->redo_trial(first, [](const Redo& r) {
                    EXPECT_EQ(r.trial.number, 1);
                    throw StudyError(StudyError::Kind::conflict, "not now");
                  });
                },
                StudyError::Kind::conflict),
            "not now");
  EXPECT_EQ(count("SELECT COUNT(*) FROM trials"), before);
  EXPECT_EQ(schedule_->trial(first).state, TrialState::completed);
  const RedoResult redo = schedule_->redo_trial(first, nothing);
  EXPECT_EQ(redo.redone.state, TrialState::redone);
  EXPECT_EQ(redo.redone.redone_by, redo.trial.id);
  EXPECT_EQ(redo.trial.redo_of, first);
  EXPECT_EQ(redo.trial.state, TrialState::pending);
  EXPECT_EQ(count("SELECT COUNT(*) FROM trials"), before + 1);
  EXPECT_EQ(schedule_->study_session(id).blocks.front().redone, 1);
  (void)schedule_->change_state(id, StudySessionEvent::abort);
  db_.exec("UPDATE trials SET state = 'aborted', started_at_ns = 3 WHERE id = 2");
  EXPECT_EQ(study_refusal_of([&] { (void)schedule_->redo_trial(2, nothing); }, StudyError::Kind::conflict),
            "study session 1 is aborted: a trial can be redone only while its session is running or paused");
}

// The trial table offers a redo exactly where redo_trial takes it: every
// listed trial's refusal is the one the redo answers with, or none and the
// redo goes through.
TEST_F(ScheduleRepositoryTest, TheTrialTableSaysWhichTrialsTheRedoTakes) {
  const std::int64_t study = study_with("experiment-4", 1);
  const std::int64_t id = schedule_->schedule_session(study, 1).id;
  const auto trials = schedule_->run_plan(id).blocks.front().trials;
  const auto nothing = [](const Redo&) {};
  const auto listed_refusal = [&](std::int64_t trial_id) {
    for (const StudyTrial& row : schedule_->study_trials(study)) {
      const Trial& t = row.trial;
      if (t.id == trial_id) return redo_refusal(t.id, t.state, t.redone_by, t.study_session_id, row.session_state);
    }
    ADD_FAILURE() << "trial " << trial_id << " is not listed";
    return std::optional<std::string>{};
  };
  // Scheduled: nothing is redone.
  EXPECT_EQ(listed_refusal(trials[0].id), "trial 1 is pending: only a completed or aborted trial can be redone");
  (void)schedule_->change_state(id, StudySessionEvent::start);
  schedule_->trial_started(trials[0].id, nanoseconds(1'000'000'000));
  (void)schedule_->trial_ended(trials[0].id, RunnerActions::Ended{trials[0].id, true, "{}", false},
                               nanoseconds(2'000'000'000));
  schedule_->trial_started(trials[1].id, nanoseconds(3'000'000'000));
  // Running, completed, pending: what the table says of each is what the redo answers.
  int refused = 0;
  for (const std::int64_t trial_id : {trials[1].id, trials[2].id}) {
    const auto said = listed_refusal(trial_id);
    ASSERT_TRUE(said.has_value()) << "trial " << trial_id;
    EXPECT_EQ(study_refusal_of([&] { (void)schedule_->redo_trial(trial_id, nothing); }, StudyError::Kind::conflict),
              *said);
    ++refused;
  }
  EXPECT_EQ(refused, 2);
  EXPECT_EQ(listed_refusal(trials[0].id), std::nullopt);
  const RedoResult redo = schedule_->redo_trial(trials[0].id, nothing);
  // Redone once: the old one is refused, saying by which; the new one is pending.
  EXPECT_EQ(listed_refusal(trials[0].id),
            "trial " + std::to_string(trials[0].id) + " is redone: only a completed or aborted trial can be redone");
  EXPECT_EQ(listed_refusal(redo.trial.id),
            "trial " + std::to_string(redo.trial.id) + " is pending: only a completed or aborted trial can be redone");
  // Aborted, its session over: refused for the session's state.
  (void)schedule_->change_state(id, StudySessionEvent::abort);
  const std::string over = "study session " + std::to_string(id) +
                           " is aborted: a trial can be redone only while its session is running or paused";
  EXPECT_EQ(schedule_->trial(trials[1].id).state, TrialState::aborted);
  EXPECT_EQ(listed_refusal(trials[1].id), over);
  EXPECT_EQ(study_refusal_of([&] { (void)schedule_->redo_trial(trials[1].id, nothing); }, StudyError::Kind::conflict),
            over);
}

TEST_F(ScheduleRepositoryTest, ASessionRunningWhenTheServerStoppedIsPausedItsRunningTrialAbortedAndRunAgain) {
  const std::int64_t study = study_with("experiment-4", 2);
  const std::int64_t running = schedule_->schedule_session(study, 1).id;
  const std::int64_t waiting = schedule_->schedule_session(study, 2).id;
  (void)schedule_->change_state(running, StudySessionEvent::start);
  const std::int64_t trial = schedule_->run_plan(running).blocks.front().trials.front().id;
  schedule_->trial_started(trial, nanoseconds(1'000'000'000));
  const std::int64_t trials_before = count("SELECT COUNT(*) FROM trials");
  // The server starts again.
  ScheduleRepository again(db_, studies_);
  const StudySession paused = again.study_session(running);
  EXPECT_EQ(paused.state, StudySessionState::paused);
  EXPECT_EQ(paused.state_reason, "the server stopped while it ran");
  EXPECT_EQ(again.study_session(waiting).state, StudySessionState::scheduled);
  const Trial interrupted = again.trial(trial);
  EXPECT_EQ(interrupted.state, TrialState::aborted);
  EXPECT_EQ(interrupted.outcome_json, R"({"aborted":"the server stopped while it ran"})");
  ASSERT_TRUE(interrupted.redone_by.has_value());
  EXPECT_EQ(count("SELECT COUNT(*) FROM trials"), trials_before + 1);
  const auto notes = again.notes(running);
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_EQ(notes[0].text,
            "interrupted: the server stopped while this session ran; its running trial was aborted and will be run "
            "again when it resumes");
  EXPECT_TRUE(again.notes(waiting).empty());
  // It resumes with the interrupted trial, in its new row; the planned count is unchanged.
  const RunnerTrial next = again.run_plan(running).blocks.front().trials.front();
  EXPECT_EQ(next.id, *interrupted.redone_by);
  EXPECT_EQ(next.number, 1);
  EXPECT_EQ(paused.progress().trials, schedule_->study_session(waiting).progress().trials);
}

TEST_F(ScheduleRepositoryTest, AProtocolMayLeaveAnInterruptedTrialAbortedAndGoOn) {
  Protocol protocol = *studies_.find_protocol("experiment-4");
  protocol.redo_interrupted_trials = false;
  const Study s = studies_.create_study(NewStudy{"no redo", protocol, 11});
  (void)studies_.create_subject(s.id, "S01", {}, "experimenter");
  const std::int64_t id = schedule_->schedule_session(s.id, 1).id;
  (void)schedule_->change_state(id, StudySessionEvent::start);
  const std::int64_t trial = schedule_->run_plan(id).blocks.front().trials.front().id;
  schedule_->trial_started(trial, nanoseconds(1'000'000'000));
  ScheduleRepository again(db_, studies_);
  EXPECT_EQ(again.trial(trial).state, TrialState::aborted);
  EXPECT_FALSE(again.trial(trial).redone_by.has_value());
  EXPECT_EQ(again.run_plan(id).blocks.front().trials.front().number, 2);
  EXPECT_EQ(again.notes(id).back().text,
            "interrupted: the server stopped while this session ran; its running trial was aborted and it resumes at "
            "its next trial (the protocol does not run interrupted trials again)");
}

TEST_F(ScheduleRepositoryTest, AStudySessionCompletesOnlyWhenEveryPlannedTrialIsDone) {
  const std::int64_t study = study_with("experiment-4", 1);
  const std::int64_t id = schedule_->schedule_session(study, 1).id;
  (void)schedule_->change_state(id, StudySessionEvent::start);
  const RunPlan plan = schedule_->run_plan(id);
  const auto total = static_cast<std::int64_t>(plan.protocol.trials_per_subject());
  EXPECT_EQ(schedule_->trials_to_run(id), total);
  EXPECT_EQ(study_refusal_of([&] { (void)schedule_->change_state(id, StudySessionEvent::complete); },
                             StudyError::Kind::conflict),
            "study session 1 has " + std::to_string(total) +
                " trials still to run: it cannot complete before every planned trial is done");
  EXPECT_FALSE(schedule_->complete_session(id));
  std::int64_t at = 1'000'000'000;
  const RunnerTrial* last = nullptr;
  for (const RunnerBlock& b : plan.blocks) {
    for (const RunnerTrial& t : b.trials) {
      if (last != nullptr) {
        schedule_->trial_started(last->id, nanoseconds(at += 1000));
        (void)schedule_->trial_ended(last->id, RunnerActions::Ended{last->id, true, "{}", false},
                                     nanoseconds(at += 1000));
      }
      last = &t;
    }
  }
  // The last trial runs: still one to go.
  schedule_->trial_started(last->id, nanoseconds(at += 1000));
  EXPECT_EQ(schedule_->trials_to_run(id), 1);
  EXPECT_FALSE(schedule_->complete_session(id));
  EXPECT_EQ(schedule_->study_session(id).state, StudySessionState::running);
  (void)schedule_->trial_ended(last->id, RunnerActions::Ended{last->id, true, "{}", false}, nanoseconds(at + 1000));
  EXPECT_TRUE(schedule_->complete_session(id));
  const StudySession done = schedule_->study_session(id);
  EXPECT_EQ(done.state, StudySessionState::completed);
  EXPECT_EQ(done.progress().completed, done.progress().trials);
  EXPECT_EQ(done.progress().trials, total);
}

TEST_F(ScheduleRepositoryTest, ARunWhoseSessionEndedIsPausedItsTrialAbortedWithTheReasonAndRunAgain) {
  const auto [id, first] = first_trial_running();
  EXPECT_EQ(schedule_->stop_run(
                id, StoppedRun{"its teleoperation session ended", std::nullopt, true, nanoseconds(3'000'000'000)}),
            0u);
  const StudySession paused = schedule_->study_session(id);
  EXPECT_EQ(paused.state, StudySessionState::paused);
  EXPECT_EQ(paused.state_reason, "its teleoperation session ended");
  const Trial cut = schedule_->trial(first.id);
  EXPECT_EQ(cut.state, TrialState::aborted);
  EXPECT_EQ(cut.outcome_json, R"({"aborted":"its teleoperation session ended"})");
  EXPECT_EQ(*cut.ended_at - *cut.started_at, nanoseconds(2'000'000'000));
  ASSERT_TRUE(cut.redone_by.has_value());
  EXPECT_EQ(schedule_->run_plan(id).blocks.front().trials.front().id, *cut.redone_by);
  EXPECT_EQ(schedule_->notes(id).back().text, "paused: its teleoperation session ended");
  EXPECT_FALSE(schedule_->has_unwritten());
  // The experimenter's resume clears the reason.
  const StudySession resumed = schedule_->change_state(id, StudySessionEvent::resume);
  EXPECT_EQ(resumed.state, StudySessionState::running);
  EXPECT_FALSE(resumed.state_reason.has_value());
}

// The database refuses every write (query_only, as a full disk refuses
// them): the stopped run shows paused, its trial end waits, and both are
// written once writes succeed again.
TEST_F(ScheduleRepositoryTest, AStopTheDatabaseRefusedIsShownPausedAndWrittenOnceItTakesWritesAgain) {
  const auto [id, first] = first_trial_running();
  db_.exec("PRAGMA query_only = ON");
  const RunnerActions::Ended end{first.id, true, R"({"caught":true})", false};
  EXPECT_THROW((void)schedule_->trial_ended(first.id, end, nanoseconds(2'000'000'000)), Error);
  EXPECT_EQ(
      schedule_->stop_run(id, StoppedRun{"a write to the database failed", end, false, nanoseconds(2'000'000'000)}),
      0u);
  EXPECT_TRUE(schedule_->has_unwritten());
  const StudySession shown = schedule_->study_session(id);
  EXPECT_EQ(shown.state, StudySessionState::paused);
  EXPECT_EQ(shown.state_reason, "a write to the database failed");
  EXPECT_EQ(count("SELECT COUNT(*) FROM study_sessions WHERE state = 'running'"), 1);
  const std::string refusal = study_refusal_of([&] { (void)schedule_->change_state(id, StudySessionEvent::resume); },
                                               StudyError::Kind::unavailable);
  EXPECT_NE(refusal.find("study session 1 cannot be written now ("), std::string::npos) << refusal;
  EXPECT_NE(refusal.find("it can resume once the database takes writes again"), std::string::npos) << refusal;
  EXPECT_EQ(schedule_->write_stopped(), 0u);
  db_.exec("PRAGMA query_only = OFF");
  EXPECT_EQ(schedule_->write_stopped(), 1u);
  EXPECT_FALSE(schedule_->has_unwritten());
  EXPECT_EQ(count("SELECT COUNT(*) FROM study_sessions WHERE state = 'paused' AND state_reason = 'a write to the "
                  "database failed'"),
            1);
  const Trial t = schedule_->trial(first.id);
  EXPECT_EQ(t.state, TrialState::completed);
  EXPECT_EQ(t.outcome_json, R"({"caught":true})");
  EXPECT_EQ(schedule_->notes(id).back().text, "paused: a write to the database failed");
  EXPECT_EQ(schedule_->change_state(id, StudySessionEvent::resume).state, StudySessionState::running);
}

TEST_F(ScheduleRepositoryTest, ANoteNamesOnlyATrialOfItsSession) {
  const std::int64_t study = study_with("experiment-4", 2);
  const std::int64_t mine = schedule_->schedule_session(study, 1).id;
  const std::int64_t theirs = schedule_->schedule_session(study, 2).id;
  const std::int64_t their_trial = schedule_->run_plan(theirs).blocks.front().trials.front().id;
  EXPECT_EQ(study_refusal_of(
                [&] {
                  (void)schedule_->add_note(mine, NewNote{"x", their_trial});
                },
                StudyError::Kind::bad_request),
            "field 'trial_id' " + std::to_string(their_trial) + " is not a trial of study session 1");
  const Note a = schedule_->add_note(mine, NewNote{"chair adjusted", std::nullopt});
  const Note b = schedule_->add_note(theirs, NewNote{"on the trial", their_trial});
  EXPECT_EQ(a.study_session_id, mine);
  EXPECT_FALSE(a.written_at.empty());
  EXPECT_EQ(b.trial_id, their_trial);
  const auto listed = schedule_->notes(theirs);
  ASSERT_EQ(listed.size(), 1u);
  EXPECT_EQ(listed[0].text, "on the trial");
  EXPECT_EQ(listed[0].id, b.id);
  EXPECT_EQ(study_refusal_of([&] { (void)schedule_->notes(99); }, StudyError::Kind::not_found), "no study session 99");
}

}  // namespace
}  // namespace leadtime::server::experiments
