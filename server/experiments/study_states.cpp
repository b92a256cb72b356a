#include "server/experiments/study_states.hpp"

#include <algorithm>

#include "server/experiments/study_error.hpp"

namespace leadtime::server::experiments {
namespace {

template <typename State, typename Event, std::size_t N>
std::optional<State> find_next(const std::array<Transition<State, Event>, N>& table, State from, Event event) noexcept {
  for (const auto& t : table) {
    if (t.from == from && t.event == event) return t.to;
  }
  return std::nullopt;
}

template <typename State, typename Event, std::size_t N>
std::vector<State> leaving(const std::array<Transition<State, Event>, N>& table, Event event) {
  std::vector<State> from;
  for (const State s : all_values<State>()) {
    if (std::any_of(table.begin(), table.end(), [&](const auto& t) { return t.from == s && t.event == event; })) {
      from.push_back(s);
    }
  }
  return from;
}

// What a trial is when it has moved by each event, for "only a … trial can be …".
constexpr std::array<std::string_view, EnumNames<TrialEvent>::names.size()> participles{
    "started", "completed", "ended as a miss", "aborted", "redone"};

}  // namespace

std::optional<StudySessionState> next_state(StudySessionState from, StudySessionEvent event) noexcept {
  return find_next(study_session_transitions, from, event);
}

std::optional<TrialState> next_state(TrialState from, TrialEvent event) noexcept {
  return find_next(trial_transitions, from, event);
}

std::vector<StudySessionState> states_leaving_by(StudySessionEvent event) {
  return leaving(study_session_transitions, event);
}

std::vector<TrialState> states_leaving_by(TrialEvent event) {
  return leaving(trial_transitions, event);
}

std::string refusal(std::int64_t study_session_id, StudySessionState from, StudySessionEvent event) {
  std::string only;
  for (const StudySessionState s : states_leaving_by(event)) {
    only += (only.empty() ? "a " : " or a ") + std::string(name_of(s)) + " one";
  }
  return "study session " + std::to_string(study_session_id) + " is " + std::string(name_of(from)) + ": it cannot " +
         std::string(name_of(event)) + " (only " + only + " can)";
}

std::string refusal(std::int64_t trial_id, TrialState from, TrialEvent event) {
  std::string only;
  for (const TrialState s : states_leaving_by(event)) only += (only.empty() ? "" : " or ") + std::string(name_of(s));
  return "trial " + std::to_string(trial_id) + " is " + std::string(name_of(from)) + ": only a " + only +
         " trial can be " + std::string(participles[static_cast<std::size_t>(event)]);
}

std::optional<std::string> redo_refusal(std::int64_t trial_id, TrialState state, std::optional<std::int64_t> redone_by,
                                        std::int64_t study_session_id, StudySessionState session_state) {
  if (!next_state(state, TrialEvent::redo)) return refusal(trial_id, state, TrialEvent::redo);
  if (redone_by) {
    return "trial " + std::to_string(trial_id) + " is run again already, as trial " + std::to_string(*redone_by);
  }
  if (!is_under_way(session_state)) {
    return "study session " + std::to_string(study_session_id) + " is " + std::string(name_of(session_state)) +
           ": a trial can be redone only while its session is running or paused";
  }
  return std::nullopt;
}

StudySessionState move(std::int64_t study_session_id, StudySessionState from, StudySessionEvent event) {
  if (const auto to = next_state(from, event)) return *to;
  throw StudyError(StudyError::Kind::conflict, refusal(study_session_id, from, event));
}

TrialState move(std::int64_t trial_id, TrialState from, TrialEvent event) {
  if (const auto to = next_state(from, event)) return *to;
  throw StudyError(StudyError::Kind::conflict, refusal(trial_id, from, event));
}

}  // namespace leadtime::server::experiments
