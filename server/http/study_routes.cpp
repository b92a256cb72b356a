#include "server/http/study_routes.hpp"

#include <nlohmann/json.hpp>
#include <string>

#include "server/experiments/consent.hpp"
#include "server/experiments/schedule_repository.hpp"
#include "server/experiments/study_repository.hpp"
#include "server/experiments/study_runs.hpp"
#include "server/http/access_routes.hpp"
#include "server/http/access.hpp"
#include "server/http/app_parts.hpp"
#include "server/http/study_json.hpp"

namespace leadtime::server {

namespace http = boost::beast::http;
using nlohmann::json;

namespace {

ApiResponse ok(json body) {
  return reply(http::status::ok, std::move(body));
}
ApiResponse created(json body) {
  return reply(http::status::created, std::move(body));
}

// A study session as the API shows it: with its operator while it runs.
json shown(const experiments::StudySession& s, AppContext& app) {
  json j = study_session_json(s);
  j["operator"] = app.runs != nullptr ? app.runs->operator_json(s.id) : json();
  return j;
}

// A start or resume that made the live session: its join link goes to the caller alone.
json with_join_link(json j, AppContext& app) {
  if (app.runs == nullptr || !j["session_id"].is_number_integer()) return j;
  const std::int64_t id = j["session_id"].get<std::int64_t>();
  const auto session = app.sessions.find_active(id);
  if (!session || !app.runs->made_session(id)) return j;
  j["join_token"] = session->info().join_token;
  j["join_url"] = join_url(id, session->info().join_token);
  return j;
}

// A study session's move: the runner drives the trials of a running study
// session; without one (or to cancel) the schedule changes its state.
ApiResponse act(const RouteCall& call, AppContext& app, experiments::StudySessionEvent event) {
  using enum experiments::StudySessionEvent;
  experiments::ScheduleRepository& schedule = schedule_repository(app);
  if (app.runs == nullptr || event == cancel) return ok(shown(schedule.change_state(call.id, event), app));
  switch (event) {
    case start:
      return ok(with_join_link(shown(app.runs->start(call.id, session_id_from(call.json())), app), app));
    case resume:
      return ok(with_join_link(shown(app.runs->resume(call.id, session_id_from(call.json())), app), app));
    case pause:
      return ok(shown(app.runs->pause(call.id), app));
    default:
      return ok(shown(app.runs->abort(call.id), app));
  }
}

// A subject's fields against what its study keeps and requires (server/experiments/consent.hpp).
void require_what_the_study_keeps(const experiments::SubjectFields& fields, const experiments::Protocol& protocol,
                                  bool registering) {
  if (const auto why = experiments::subject_fields_refusal(fields, protocol.anonymous, registering)) {
    throw experiments::StudyError(experiments::StudyError::Kind::bad_request, *why);
  }
}

}  // namespace

ApiResponse list_protocols(const RouteCall&, AppContext& app) {
  return ok(protocols_json(study_repository(app).protocols()));
}

ApiResponse list_studies(const RouteCall&, AppContext& app) {
  return ok(studies_json(study_repository(app).studies()));
}

ApiResponse create_study(const RouteCall& call, AppContext& app) {
  experiments::StudyRepository& studies = study_repository(app);
  return created(study_json(studies.create_study(new_study_from(call.json(), studies.protocols()))));
}

ApiResponse get_study(const RouteCall& call, AppContext& app) {
  return ok(study_json(study_repository(app).study(call.id)));
}

ApiResponse delete_study(const RouteCall& call, AppContext& app) {
  study_repository(app).delete_study(call.id);
  return ok(json{{"deleted", call.id}});
}

ApiResponse archive_study(const RouteCall& call, AppContext& app) {
  return ok(study_json(study_repository(app).archive_study(call.id)));
}

ApiResponse list_study_sessions(const RouteCall& call, AppContext& app) {
  json list = study_sessions_json(schedule_repository(app).study_sessions(call.id));
  for (json& s : list["sessions"]) {
    s["operator"] = app.runs != nullptr ? app.runs->operator_json(s["id"].get<std::int64_t>()) : json();
  }
  return ok(std::move(list));
}

ApiResponse schedule_study_session(const RouteCall& call, AppContext& app) {
  study_repository(app).require_study(call.id, true);  // a missing or archived study before the body's faults
  const std::int64_t subject_id = subject_id_from(call.json());
  return created(study_session_json(schedule_repository(app).schedule_session(call.id, subject_id)));
}

ApiResponse list_study_trials(const RouteCall& call, AppContext& app) {
  experiments::StudyRuns* runs = app.runs;
  return ok(
      study_trials_json(schedule_repository(app).study_trials(call.id), [runs](const experiments::StudyTrial& row) {
        return runs != nullptr ? runs->redo_refusal_in_run(row.trial.id, row.trial.study_session_id, row.trial.block_id)
                               : std::nullopt;
      }));
}

ApiResponse list_subjects(const RouteCall& call, AppContext& app) {
  return ok(subjects_json(study_repository(app).subjects(call.id)));
}

ApiResponse create_subject(const RouteCall& call, AppContext& app) {
  experiments::StudyRepository& studies = study_repository(app);
  studies.require_study(call.id, true);  // a missing or archived study before the body's faults
  const SubjectRequest made = subject_request_from(call.json(), true, experiments::utc_today());
  require_what_the_study_keeps(made.fields, studies.study_protocol(call.id), true);
  return created(subject_json(studies.create_subject(call.id, made.code, made.fields, to_string(call.caller))));
}

ApiResponse get_subject(const RouteCall& call, AppContext& app) {
  return ok(subject_json(study_repository(app).subject(call.id)));
}

ApiResponse update_subject(const RouteCall& call, AppContext& app) {
  experiments::StudyRepository& studies = study_repository(app);
  const experiments::Subject subject = studies.subject(call.id);  // a missing subject before the body's faults
  const SubjectRequest change = subject_request_from(call.json(), false, experiments::utc_today());
  require_what_the_study_keeps(change.fields, studies.study_protocol(subject.study_id), false);
  return ok(subject_json(studies.update_subject(call.id, change.fields, to_string(call.caller))));
}

ApiResponse delete_subject(const RouteCall& call, AppContext& app) {
  study_repository(app).delete_subject(call.id);
  return ok(json{{"deleted", call.id}});
}

ApiResponse get_identity(const RouteCall& call, AppContext& app) {
  return ok(identity_json(call.id, study_repository(app).identity(call.id)));
}

ApiResponse get_identity_history(const RouteCall& call, AppContext& app) {
  return ok(identity_history_json(call.id, study_repository(app).identity_history(call.id)));
}

ApiResponse archive_subject(const RouteCall& call, AppContext& app) {
  return ok(subject_json(study_repository(app).archive_subject(call.id)));
}

ApiResponse get_study_session(const RouteCall& call, AppContext& app) {
  return ok(shown(schedule_repository(app).study_session(call.id), app));
}

ApiResponse list_notes(const RouteCall& call, AppContext& app) {
  return ok(notes_json(schedule_repository(app).notes(call.id)));
}

ApiResponse add_note(const RouteCall& call, AppContext& app) {
  experiments::ScheduleRepository& schedule = schedule_repository(app);
  schedule.require_study_session(call.id);  // a missing study session before the body's faults
  return created(note_json(schedule.add_note(call.id, note_from(call.json()))));
}

ApiResponse start_study_session(const RouteCall& call, AppContext& app) {
  return act(call, app, experiments::StudySessionEvent::start);
}
ApiResponse pause_study_session(const RouteCall& call, AppContext& app) {
  return act(call, app, experiments::StudySessionEvent::pause);
}
ApiResponse resume_study_session(const RouteCall& call, AppContext& app) {
  return act(call, app, experiments::StudySessionEvent::resume);
}
ApiResponse abort_study_session(const RouteCall& call, AppContext& app) {
  return act(call, app, experiments::StudySessionEvent::abort);
}
ApiResponse cancel_study_session(const RouteCall& call, AppContext& app) {
  return act(call, app, experiments::StudySessionEvent::cancel);
}
ApiResponse go_study_session(const RouteCall& call, AppContext& app) {
  experiments::ScheduleRepository& schedule = schedule_repository(app);
  schedule.require_study_session(call.id);  // a missing study session: 404
  if (app.runs == nullptr) {
    return api_error(http::status::conflict, "study session " + std::to_string(call.id) + " is not running");
  }
  return ok(shown(app.runs->go(call.id), app));
}

ApiResponse get_trial(const RouteCall& call, AppContext& app) {
  return ok(trial_json(schedule_repository(app).trial(call.id)));
}

ApiResponse redo_trial(const RouteCall& call, AppContext& app) {
  experiments::ScheduleRepository& schedule = schedule_repository(app);
  if (app.runs != nullptr) return created(redo_json(app.runs->redo(call.id)));
  return created(redo_json(schedule.redo_trial(call.id, [](const experiments::Redo&) {})));
}

}  // namespace leadtime::server
