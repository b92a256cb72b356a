#pragma once

// The study data's JSON at the HTTP boundary (README "API", docs/openapi.json):
// request bodies checked field by field into the structs of
// server/experiments/study_model.hpp — a fault is a StudyError (bad request)
// whose message names the field — and those structs as the API shows them.

#include <chrono>
#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "server/experiments/protocol.hpp"
#include "server/experiments/schedule_repository.hpp"
#include "server/experiments/study_model.hpp"

namespace leadtime::server {

// {"name", "protocol": a template's name, or "protocol_definition": a whole
// protocol object, optional "seed"}; without a seed, a random one.
[[nodiscard]] experiments::NewStudy new_study_from(const nlohmann::json& body,
                                                   const std::vector<experiments::Protocol>& templates);

// {"code", "age", "sex", "handedness", "familiarity": {…}, "stereo": {…},
// "identity": {…}}: `creating` needs the code; an update may not change it
// (`code` is then left empty). The identity's consent date is checked
// against `today` (experiments::consent_date_refusal), its name is not blank.
// What the study requires is experiments::subject_fields_refusal's.
struct SubjectRequest {
  std::string code;
  experiments::SubjectFields fields;
};
[[nodiscard]] SubjectRequest subject_request_from(const nlohmann::json& body, bool creating,
                                                  std::chrono::sys_days today);

// {"subject_id"}: whom to schedule.
[[nodiscard]] std::int64_t subject_id_from(const nlohmann::json& body);
// {"text", optional "trial_id"}.
[[nodiscard]] experiments::NewNote note_from(const nlohmann::json& body);
// {optional "session_id"}: the teleoperation session a study session runs in.
[[nodiscard]] std::optional<std::int64_t> session_id_from(const nlohmann::json& body);

// {"protocols": [each template with its trials per subject]}.
[[nodiscard]] nlohmann::json protocols_json(const std::vector<experiments::Protocol>& templates);
[[nodiscard]] nlohmann::json study_json(const experiments::Study& study);
[[nodiscard]] nlohmann::json studies_json(const std::vector<experiments::Study>& studies);
// Without the identity; consent_recorded when it was read.
[[nodiscard]] nlohmann::json subject_json(const experiments::Subject& subject);
[[nodiscard]] nlohmann::json subjects_json(const std::vector<experiments::Subject>& subjects);
[[nodiscard]] nlohmann::json identity_json(std::int64_t subject_id, const experiments::SubjectIdentity& identity);
// {"subject_id", "changes": [{"id", "changed_at", "changed_by", "field", "old_value", "new_value"}, …]}.
[[nodiscard]] nlohmann::json identity_history_json(std::int64_t subject_id,
                                                   const std::vector<experiments::IdentityChange>& changes);
// Its blocks with their progress, and the progress of all.
[[nodiscard]] nlohmann::json study_session_json(const experiments::StudySession& session);
[[nodiscard]] nlohmann::json study_sessions_json(const std::vector<experiments::StudySession>& sessions);
// A note just written, with its study session.
[[nodiscard]] nlohmann::json note_json(const experiments::Note& note);
[[nodiscard]] nlohmann::json notes_json(const std::vector<experiments::Note>& notes);
[[nodiscard]] nlohmann::json trial_json(const experiments::Trial& trial);
// {"trials": [each with its subject's code, its block and its outcome (null
// when none, or when what the row holds is not a JSON object)]}.
// Each row with redo_allowed and redo_refusal: the schedule's rule
// (experiments::redo_refusal), then `refused_in_run` (the runner's, for a
// session running now; it may be empty).
[[nodiscard]] nlohmann::json study_trials_json(
    const std::vector<experiments::StudyTrial>& trials,
    const std::function<std::optional<std::string>(const experiments::StudyTrial&)>& refused_in_run = {});
// {"trial": the new one, "redone": the old one}.
[[nodiscard]] nlohmann::json redo_json(const experiments::RedoResult& redo);

}  // namespace leadtime::server
