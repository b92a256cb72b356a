#pragma once

// Studies and their subjects in the database (migrations/0004_experiments.sql;
// design "Experiments"): a study runs one protocol, stored whole as it was
// when the study was made; a subject is a pseudonymous code within a study
// with the answers the analyses use, and whoever they are (name, contact,
// consent) is kept in a table of its own that no listing or export reads.
// Nothing with recorded data is ever deleted: archive it instead.
//
// Every input is a JSON body checked field by field; a fault is a
// StudyError with the HTTP status it means and a message naming the field.
// Runs on the server's io thread with its own connection (small, rare
// writes; the recorder keeps the samples).

#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "server/experiments/protocol.hpp"
#include "server/experiments/trial_runner.hpp"
#include "server/storage/database.hpp"

namespace leadtime::server::experiments {

class StudyError : public std::runtime_error {
 public:
  enum class Kind : std::uint8_t { bad_request, not_found, conflict };
  StudyError(Kind kind, const std::string& message) : std::runtime_error(message), kind_(kind) {}
  [[nodiscard]] Kind kind() const noexcept { return kind_; }

 private:
  Kind kind_;
};

class StudyStore {
 public:
  // `protocols`: the templates a study may name (load_protocol_directory).
  // A study session left running by a server that stopped is paused, its
  // running trial aborted (and a note says so): it resumes at its next trial.
  StudyStore(storage::Database& db, std::vector<Protocol> protocols);

  [[nodiscard]] const std::vector<Protocol>& protocols() const noexcept { return protocols_; }
  [[nodiscard]] nlohmann::json protocols_json() const;

  // {"name", "protocol": a template's name, or "protocol_definition": a
  // whole protocol object, optional "seed"} → the study.
  [[nodiscard]] nlohmann::json create_study(const nlohmann::json& body);
  [[nodiscard]] nlohmann::json list_studies();
  [[nodiscard]] nlohmann::json study(std::int64_t id);
  // A study with subjects is refused (archive it); one without is deleted.
  void delete_study(std::int64_t id);
  [[nodiscard]] nlohmann::json archive_study(std::int64_t id);

  // {"code", "age", "sex", "handedness", "familiarity": {…}, "stereo": {…},
  // "identity": {…}} → the subject (without the identity).
  [[nodiscard]] nlohmann::json create_subject(std::int64_t study_id, const nlohmann::json& body);
  [[nodiscard]] nlohmann::json list_subjects(std::int64_t study_id);
  [[nodiscard]] nlohmann::json subject(std::int64_t id);
  // The same fields as creation, each optional; the code stays.
  [[nodiscard]] nlohmann::json update_subject(std::int64_t id, const nlohmann::json& body);
  [[nodiscard]] nlohmann::json identity(std::int64_t subject_id);
  // A subject with a schedule is refused (archive it); one without is deleted with its identity.
  void delete_subject(std::int64_t id);
  [[nodiscard]] nlohmann::json archive_subject(std::int64_t id);

  // {"subject_id"} → a study session for that subject, its conditions in the
  // order of the balanced Latin square's least-used row (a cancelled
  // session gave its row back), its blocks and trials planned. One session
  // per subject at a time.
  [[nodiscard]] nlohmann::json schedule_session(std::int64_t study_id, const nlohmann::json& body);
  [[nodiscard]] nlohmann::json list_study_sessions(std::int64_t study_id);
  // Its state, order and every block with its trials' progress.
  [[nodiscard]] nlohmann::json study_session(std::int64_t id);
  // start (scheduled → running), pause (running → paused), resume (paused →
  // running), abort (running or paused → aborted, a running trial aborted
  // with it), cancel (scheduled → cancelled, giving its row back).
  [[nodiscard]] nlohmann::json change_state(std::int64_t id, std::string_view action);
  // {"text", optional "trial_id"} → the note.
  [[nodiscard]] nlohmann::json add_note(std::int64_t study_session_id, const nlohmann::json& body);
  [[nodiscard]] nlohmann::json notes(std::int64_t study_session_id);
  // Every trial of the study's sessions, in the order run (session, block,
  // number), each with its subject's code, its block and its outcome:
  // {"trials": [{"id", "study_session_id", "subject_id", "subject_code",
  // "block_id", "block_position", "block_kind", "condition", "system",
  // "interface", "number", "set_number", "recorded", "state", "redo_of",
  // "started_at_ns", "ended_at_ns", "outcome": object or null}]}.
  [[nodiscard]] nlohmann::json study_trials(std::int64_t study_id);

  // For the trial runner: the session's protocol and its blocks with the
  // trials still to run (pending ones), in order.
  struct RunPlan {
    Protocol protocol;
    std::vector<RunnerBlock> blocks;
  };
  [[nodiscard]] RunPlan run_plan(std::int64_t study_session_id);
  void bind_session(std::int64_t study_session_id, std::int64_t session_id);
  void trial_started(std::int64_t trial_id, std::int64_t at_ns);
  // Writes the end down; a redo adds the same trial again as a new pending
  // row (the old one kept, marked) and returns its id.
  [[nodiscard]] std::optional<std::int64_t> trial_ended(std::int64_t trial_id, const RunnerActions::Ended& end,
                                                        std::int64_t at_ns);
  void complete_session(std::int64_t study_session_id);

  // The experimenter's redo: a completed or aborted trial of a study session
  // still under way is marked 'redone' and a new pending trial takes its
  // place (redo_of names the old one). `check` sees the new trial before
  // anything is written and may refuse it with a StudyError.
  struct Redo {
    std::int64_t study_session_id = 0;
    std::int64_t block_id = 0;
    RunnerTrial trial;  // the new one
  };
  [[nodiscard]] nlohmann::json redo_trial(std::int64_t trial_id, const std::function<void(const Redo&)>& check);
  // One trial, as the API shows it.
  [[nodiscard]] nlohmann::json trial(std::int64_t id);

 private:
  [[nodiscard]] const Protocol* find_protocol(const std::string& name) const noexcept;
  void require_study(std::int64_t id, bool active);
  void write_subject_fields(std::int64_t id, const nlohmann::json& body, bool creating);
  void recover_interrupted();
  [[nodiscard]] Protocol study_protocol(std::int64_t study_id);

  storage::Database& db_;
  std::vector<Protocol> protocols_;
};

// The protocol as JSON, as the API shows it and a study stores it.
[[nodiscard]] nlohmann::json protocol_json(const Protocol& p);

}  // namespace leadtime::server::experiments
