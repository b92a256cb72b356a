#include "server/http/study_routes.hpp"

#include <nlohmann/json.hpp>
#include <string>

#include "server/experiments/study_runs.hpp"
#include "server/experiments/study_store.hpp"
#include "server/http/app_parts.hpp"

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

// A study session's action ("start", "pause", …): the runner drives the
// trials of a running study session; without one the store changes its state.
ApiResponse act(const RouteCall& call, AppContext& app, std::string_view action) {
  experiments::StudyStore& store = study_store(app);
  if (app.runs == nullptr || action == "cancel") return ok(store.change_state(call.id, action));
  if (action == "start") return ok(app.runs->start(call.id, call.json()));
  if (action == "resume") return ok(app.runs->resume(call.id, call.json()));
  if (action == "pause") return ok(app.runs->pause(call.id));
  return ok(app.runs->abort(call.id));
}

}  // namespace

ApiResponse list_protocols(const RouteCall&, AppContext& app) {
  return ok(study_store(app).protocols_json());
}

ApiResponse list_studies(const RouteCall&, AppContext& app) {
  return ok(study_store(app).list_studies());
}

ApiResponse create_study(const RouteCall& call, AppContext& app) {
  return created(study_store(app).create_study(call.json()));
}

ApiResponse get_study(const RouteCall& call, AppContext& app) {
  return ok(study_store(app).study(call.id));
}

ApiResponse delete_study(const RouteCall& call, AppContext& app) {
  study_store(app).delete_study(call.id);
  return ok(json{{"deleted", call.id}});
}

ApiResponse archive_study(const RouteCall& call, AppContext& app) {
  return ok(study_store(app).archive_study(call.id));
}

ApiResponse list_study_sessions(const RouteCall& call, AppContext& app) {
  return ok(study_store(app).list_study_sessions(call.id));
}

ApiResponse schedule_study_session(const RouteCall& call, AppContext& app) {
  return created(study_store(app).schedule_session(call.id, call.json()));
}

ApiResponse list_study_trials(const RouteCall& call, AppContext& app) {
  return ok(study_store(app).study_trials(call.id));
}

ApiResponse list_subjects(const RouteCall& call, AppContext& app) {
  return ok(study_store(app).list_subjects(call.id));
}

ApiResponse create_subject(const RouteCall& call, AppContext& app) {
  return created(study_store(app).create_subject(call.id, call.json()));
}

ApiResponse get_subject(const RouteCall& call, AppContext& app) {
  return ok(study_store(app).subject(call.id));
}

ApiResponse update_subject(const RouteCall& call, AppContext& app) {
  return ok(study_store(app).update_subject(call.id, call.json()));
}

ApiResponse delete_subject(const RouteCall& call, AppContext& app) {
  study_store(app).delete_subject(call.id);
  return ok(json{{"deleted", call.id}});
}

ApiResponse get_identity(const RouteCall& call, AppContext& app) {
  return ok(study_store(app).identity(call.id));
}

ApiResponse archive_subject(const RouteCall& call, AppContext& app) {
  return ok(study_store(app).archive_subject(call.id));
}

ApiResponse get_study_session(const RouteCall& call, AppContext& app) {
  return ok(study_store(app).study_session(call.id));
}

ApiResponse list_notes(const RouteCall& call, AppContext& app) {
  return ok(study_store(app).notes(call.id));
}

ApiResponse add_note(const RouteCall& call, AppContext& app) {
  return created(study_store(app).add_note(call.id, call.json()));
}

ApiResponse start_study_session(const RouteCall& call, AppContext& app) {
  return act(call, app, "start");
}
ApiResponse pause_study_session(const RouteCall& call, AppContext& app) {
  return act(call, app, "pause");
}
ApiResponse resume_study_session(const RouteCall& call, AppContext& app) {
  return act(call, app, "resume");
}
ApiResponse abort_study_session(const RouteCall& call, AppContext& app) {
  return act(call, app, "abort");
}
ApiResponse cancel_study_session(const RouteCall& call, AppContext& app) {
  return act(call, app, "cancel");
}

ApiResponse get_trial(const RouteCall& call, AppContext& app) {
  return ok(study_store(app).trial(call.id));
}

ApiResponse redo_trial(const RouteCall& call, AppContext& app) {
  experiments::StudyStore& store = study_store(app);
  if (app.runs != nullptr) return created(app.runs->redo(call.id));
  return created(store.redo_trial(call.id, [](const experiments::StudyStore::Redo&) {}));
}

}  // namespace leadtime::server
