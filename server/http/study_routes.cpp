#include "server/http/study_routes.hpp"

#include <nlohmann/json.hpp>
#include <string>

#include "server/experiments/schedule_repository.hpp"
#include "server/experiments/study_repository.hpp"
#include "server/experiments/study_runs.hpp"
#include "server/http/study_json.hpp"

namespace leadtime::server {

namespace http = boost::beast::http;
using experiments::StudyError;
using nlohmann::json;

namespace {

ApiResponse respond(http::status status, json body) { return {status, std::move(body), ""}; }

ApiResponse refusal(const StudyError& e) {
  const http::status status = e.kind() == StudyError::Kind::not_found  ? http::status::not_found
                              : e.kind() == StudyError::Kind::conflict ? http::status::conflict
                                                                       : http::status::bad_request;
  return respond(status, json{{"error", e.what()}});
}

ApiResponse not_allowed(http::verb method, std::string_view path, const char* allow) {
  ApiResponse r = respond(http::status::method_not_allowed,
                          json{{"error", std::string(http::to_string(method)) + " is not allowed on " +
                                             std::string(path) + " (allowed: " + allow + ")"}});
  r.allow = allow;
  return r;
}

json body_json(std::string_view body) {
  if (body.find_first_not_of(" \t\r\n") == std::string_view::npos) return json::object();
  try {
    return json::parse(body);
  } catch (const json::exception& e) {
    throw StudyError(StudyError::Kind::bad_request, std::string("malformed JSON body: ") + e.what());
  }
}

// "/api/studies/12/subjects" with prefix "/api/studies/" → id 12, rest "/subjects".
struct Parsed {
  std::int64_t id = 0;
  std::string_view rest;
};
std::optional<Parsed> split_id(std::string_view path, std::string_view prefix) {
  if (!path.starts_with(prefix)) return std::nullopt;
  const std::string_view tail = path.substr(prefix.size());
  const auto slash = tail.find('/');
  const auto id = parse_session_id(tail.substr(0, slash));
  if (!id) return std::nullopt;
  return Parsed{*id, slash == std::string_view::npos ? std::string_view() : tail.substr(slash)};
}

ApiResponse studies_route(http::verb method, std::string_view path, std::string_view body, AppContext& app) {
  experiments::StudyRepository& store = *app.studies;
  if (path == "/api/studies") {
    if (method == http::verb::get) return respond(http::status::ok, studies_json(store.studies()));
    if (method == http::verb::post) {
      return respond(http::status::created, study_json(store.create_study(new_study_from(body_json(body), store.protocols()))));
    }
    return not_allowed(method, path, "GET, POST");
  }
  const auto p = split_id(path, "/api/studies/");
  if (!p) return respond(http::status::not_found, json{{"error", "no route for " + std::string(path)}});
  if (p->rest.empty()) {
    if (method == http::verb::get) return respond(http::status::ok, study_json(store.study(p->id)));
    if (method == http::verb::delete_) {
      store.delete_study(p->id);
      return respond(http::status::ok, json{{"deleted", p->id}});
    }
    return not_allowed(method, path, "GET, DELETE");
  }
  if (p->rest == "/archive") {
    if (method == http::verb::post) return respond(http::status::ok, study_json(store.archive_study(p->id)));
    return not_allowed(method, path, "POST");
  }
  if (p->rest == "/sessions") {
    if (method == http::verb::get) return respond(http::status::ok, study_sessions_json(app.schedule->study_sessions(p->id)));
    if (method == http::verb::post) {
      store.require_study(p->id, true);  // a missing or archived study before the body's faults
      const std::int64_t subject_id = subject_id_from(body_json(body));
      return respond(http::status::created, study_session_json(app.schedule->schedule_session(p->id, subject_id)));
    }
    return not_allowed(method, path, "GET, POST");
  }
  if (p->rest == "/trials") {
    if (method == http::verb::get) return respond(http::status::ok, study_trials_json(app.schedule->study_trials(p->id)));
    return not_allowed(method, path, "GET");
  }
  if (p->rest == "/subjects") {
    if (method == http::verb::get) return respond(http::status::ok, subjects_json(store.subjects(p->id)));
    if (method == http::verb::post) {
      store.require_study(p->id, true);  // a missing or archived study before the body's faults
      const SubjectRequest made = subject_request_from(body_json(body), true);
      return respond(http::status::created, subject_json(store.create_subject(p->id, made.code, made.fields)));
    }
    return not_allowed(method, path, "GET, POST");
  }
  return respond(http::status::not_found, json{{"error", "no route for " + std::string(path)}});
}

ApiResponse subjects_route(http::verb method, std::string_view path, std::string_view body,
                           experiments::StudyRepository& store) {
  const auto p = split_id(path, "/api/subjects/");
  if (!p) return respond(http::status::not_found, json{{"error", "no route for " + std::string(path)}});
  if (p->rest.empty()) {
    if (method == http::verb::get) return respond(http::status::ok, subject_json(store.subject(p->id)));
    if (method == http::verb::patch) {
      (void)store.subject(p->id);  // a missing subject before the body's faults
      const SubjectRequest change = subject_request_from(body_json(body), false);
      return respond(http::status::ok, subject_json(store.update_subject(p->id, change.fields)));
    }
    if (method == http::verb::delete_) {
      store.delete_subject(p->id);
      return respond(http::status::ok, json{{"deleted", p->id}});
    }
    return not_allowed(method, path, "GET, PATCH, DELETE");
  }
  if (p->rest == "/identity") {
    if (method == http::verb::get) return respond(http::status::ok, identity_json(p->id, store.identity(p->id)));
    return not_allowed(method, path, "GET");
  }
  if (p->rest == "/archive") {
    if (method == http::verb::post) return respond(http::status::ok, subject_json(store.archive_subject(p->id)));
    return not_allowed(method, path, "POST");
  }
  return respond(http::status::not_found, json{{"error", "no route for " + std::string(path)}});
}

ApiResponse study_sessions_route(http::verb method, std::string_view path, std::string_view body, AppContext& app) {
  experiments::ScheduleRepository& store = *app.schedule;
  const auto p = split_id(path, "/api/study-sessions/");
  if (!p) return respond(http::status::not_found, json{{"error", "no route for " + std::string(path)}});
  if (p->rest.empty()) {
    if (method == http::verb::get) return respond(http::status::ok, study_session_json(store.study_session(p->id)));
    return not_allowed(method, path, "GET");
  }
  if (p->rest == "/notes") {
    if (method == http::verb::get) return respond(http::status::ok, notes_json(store.notes(p->id)));
    if (method == http::verb::post) {
      store.require_study_session(p->id);  // a missing study session before the body's faults
      return respond(http::status::created, note_json(store.add_note(p->id, note_from(body_json(body)))));
    }
    return not_allowed(method, path, "GET, POST");
  }
  for (const std::string_view action : {"start", "pause", "resume", "abort", "cancel"}) {
    if (p->rest.size() == action.size() + 1 && p->rest.substr(1) == action) {
      if (method != http::verb::post) return not_allowed(method, path, "POST");
      const auto event = *experiments::from_name<experiments::StudySessionEvent>(action);
      if (app.runs == nullptr || event == experiments::StudySessionEvent::cancel) {
        return respond(http::status::ok, study_session_json(store.change_state(p->id, event)));
      }
      // The runner drives the trials of a running study session.
      if (action == "start") {
        return respond(http::status::ok, study_session_json(app.runs->start(p->id, session_id_from(body_json(body)))));
      }
      if (action == "resume") {
        return respond(http::status::ok, study_session_json(app.runs->resume(p->id, session_id_from(body_json(body)))));
      }
      if (action == "pause") return respond(http::status::ok, study_session_json(app.runs->pause(p->id)));
      return respond(http::status::ok, study_session_json(app.runs->abort(p->id)));
    }
  }
  return respond(http::status::not_found, json{{"error", "no route for " + std::string(path)}});
}

ApiResponse trials_route(http::verb method, std::string_view path, AppContext& app) {
  const auto p = split_id(path, "/api/trials/");
  if (!p) return respond(http::status::not_found, json{{"error", "no route for " + std::string(path)}});
  if (p->rest.empty()) {
    if (method == http::verb::get) return respond(http::status::ok, trial_json(app.schedule->trial(p->id)));
    return not_allowed(method, path, "GET");
  }
  if (p->rest == "/redo") {
    if (method != http::verb::post) return not_allowed(method, path, "POST");
    if (app.runs != nullptr) return respond(http::status::created, redo_json(app.runs->redo(p->id)));
    return respond(http::status::created, redo_json(app.schedule->redo_trial(p->id, [](const experiments::Redo&) {})));
  }
  return respond(http::status::not_found, json{{"error", "no route for " + std::string(path)}});
}

}  // namespace

std::optional<ApiResponse> handle_study_api(http::verb method, std::string_view path, std::string_view body,
                                            AppContext& app) {
  const bool ours = path == "/api/protocols" || path == "/api/studies" || path.starts_with("/api/studies/") ||
                    path.starts_with("/api/subjects/") || path.starts_with("/api/study-sessions/") ||
                    path.starts_with("/api/trials/");
  if (!ours) return std::nullopt;
  if (app.studies == nullptr || app.schedule == nullptr) {
    return respond(http::status::service_unavailable, json{{"error", "studies are not available on this server"}});
  }
  try {
    if (path == "/api/protocols") {
      if (method != http::verb::get) return not_allowed(method, path, "GET");
      return respond(http::status::ok, protocols_json(app.studies->protocols()));
    }
    if (path.starts_with("/api/subjects/")) return subjects_route(method, path, body, *app.studies);
    if (path.starts_with("/api/study-sessions/")) return study_sessions_route(method, path, body, app);
    if (path.starts_with("/api/trials/")) return trials_route(method, path, app);
    return studies_route(method, path, body, app);
  } catch (const StudyError& e) {
    return refusal(e);
  }
}

}  // namespace leadtime::server
