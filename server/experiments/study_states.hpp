#pragma once

// The states of a study session and of a trial as the database holds them
// (migrations/0005_schedule.sql, 0010_state_checks.sql), and the moves
// between them: one transition table each, state × event → state. The
// schedule's repository (schedule_repository.hpp) and the runners
// (study_runs.hpp, trial_runner.hpp) move a state only through these tables;
// a move a table does not have is refused with the message the API answers
// 409 with.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "server/experiments/enum_names.hpp"

namespace leadtime::server::experiments {

enum class StudySessionState : std::uint8_t { scheduled, running, paused, completed, aborted, cancelled };
// The experimenter's five (POST /api/study-sessions/{id}/ACTION), then the
// runner's: complete (its last trial ended; refused while any planned trial
// is still to run, ScheduleRepository::change_state) and interrupt (the
// server stopped while it ran; paused when the server starts again). A run
// that stops by itself (its teleoperation session ended, a write to the
// database failed) pauses, with the reason in state_reason.
enum class StudySessionEvent : std::uint8_t { start, pause, resume, abort, cancel, complete, interrupt };

enum class TrialState : std::uint8_t { pending, running, completed, aborted, redone };
// start: its go. complete: its outcome. miss: an outcome the protocol runs
// again (redo_missed), the trial kept as redone. abort: no outcome in time,
// its study session aborted, its teleoperation session ended, or the server
// stopped while it ran (the reason in its outcome, {"aborted": …}); all but
// the study session's abort add the same trial again as a new pending row
// (the server's stop unless the protocol's redo_interrupted_trials is false).
// redo: the experimenter's, of a trial that has ended.
enum class TrialEvent : std::uint8_t { start, complete, miss, abort, redo };

template <>
struct EnumNames<StudySessionState> {
  static constexpr std::array<std::string_view, 6> names{"scheduled", "running", "paused",
                                                         "completed", "aborted", "cancelled"};
};
template <>
struct EnumNames<StudySessionEvent> {
  static constexpr std::array<std::string_view, 7> names{"start",  "pause",    "resume",   "abort",
                                                         "cancel", "complete", "interrupt"};
};
template <>
struct EnumNames<TrialState> {
  static constexpr std::array<std::string_view, 5> names{"pending", "running", "completed", "aborted", "redone"};
};
template <>
struct EnumNames<TrialEvent> {
  static constexpr std::array<std::string_view, 5> names{"start", "complete", "miss", "abort", "redo"};
};

template <typename State, typename Event>
struct Transition {
  State from;
  Event event;
  State to;
};

// The study session's moves. A pause takes effect between trials; a study
// session whose last trial ended while the experimenter's pause waited is
// completed all the same.
inline constexpr auto study_session_transitions = [] {
  using enum StudySessionState;
  using enum StudySessionEvent;
  return std::array<Transition<StudySessionState, StudySessionEvent>, 9>{{
      {scheduled, start, running},
      {running, pause, paused},
      {paused, resume, running},
      {running, abort, aborted},
      {paused, abort, aborted},
      {scheduled, cancel, cancelled},
      {running, complete, completed},
      {paused, complete, completed},
      {running, interrupt, paused},
  }};
}();

// A trial's moves. A redo keeps the old trial, marked redone; its
// replacement is a new pending trial.
inline constexpr auto trial_transitions = [] {
  using enum TrialState;
  using enum TrialEvent;
  return std::array<Transition<TrialState, TrialEvent>, 6>{{
      {pending, start, running},
      {running, complete, completed},
      {running, miss, redone},
      {running, abort, aborted},
      {completed, redo, redone},
      {aborted, redo, redone},
  }};
}();

// The state `event` leads to from `from`, or nothing when the table has no such move.
[[nodiscard]] std::optional<StudySessionState> next_state(StudySessionState from, StudySessionEvent event) noexcept;
[[nodiscard]] std::optional<TrialState> next_state(TrialState from, TrialEvent event) noexcept;

// The states `event` moves from, in their enum's order.
[[nodiscard]] std::vector<StudySessionState> states_leaving_by(StudySessionEvent event);
[[nodiscard]] std::vector<TrialState> states_leaving_by(TrialEvent event);

// Why a move is refused, as the API answers it (409): "study session 7 is
// scheduled: it cannot pause (only a running one can)"; "trial 9 is
// pending: only a completed or aborted trial can be redone".
[[nodiscard]] std::string refusal(std::int64_t study_session_id, StudySessionState from, StudySessionEvent event);
[[nodiscard]] std::string refusal(std::int64_t trial_id, TrialState from, TrialEvent event);

// Why the experimenter's redo of trial `trial_id` is refused, or nothing:
// only a completed or aborted trial, not run again already (`redone_by`),
// of a study session under way (running or paused). The redo and the trial
// table's redo_allowed both ask this.
[[nodiscard]] std::optional<std::string> redo_refusal(std::int64_t trial_id, TrialState state,
                                                      std::optional<std::int64_t> redone_by,
                                                      std::int64_t study_session_id, StudySessionState session_state);

// The state after the move, or StudyError (conflict) with its refusal.
[[nodiscard]] StudySessionState move(std::int64_t study_session_id, StudySessionState from, StudySessionEvent event);
[[nodiscard]] TrialState move(std::int64_t trial_id, TrialState from, TrialEvent event);

// Over: completed, aborted or cancelled (it has an end time). A subject has
// at most one study session that is not.
[[nodiscard]] constexpr bool is_over(StudySessionState s) noexcept {
  return s == StudySessionState::completed || s == StudySessionState::aborted || s == StudySessionState::cancelled;
}
// Under way: started and not over (running or paused); its trials may be redone.
[[nodiscard]] constexpr bool is_under_way(StudySessionState s) noexcept {
  return s == StudySessionState::running || s == StudySessionState::paused;
}

}  // namespace leadtime::server::experiments
