#include "server/http/session_routes.hpp"

#include "server/config/json_fields.hpp"
#include "server/experiments/study_runs.hpp"
#include "server/http/access_routes.hpp"
#include "shared/core/error.hpp"
#include "shared/core/utc_text.hpp"
#include "shared/core/version.hpp"
#include "shared/protocol/wire.hpp"

namespace leadtime::server {

namespace http = boost::beast::http;
using nlohmann::json;

ApiResponse get_health(const RouteCall&, AppContext& app) {
  const double uptime = std::chrono::duration<double>(std::chrono::steady_clock::now() - app.started).count();
  const auto rec = app.recorder.stats();
  // Degraded while commits fail; once one succeeds the failures are history (their count, the last error and its time).
  const bool recorder_ok = rec.failing == 0;
  const auto in_ms = [](std::chrono::nanoseconds d) { return std::chrono::duration<double, std::milli>(d).count(); };
  json recorder = {{"written", rec.written},
                   {"pending", rec.pending},
                   {"dropped", rec.dropped},
                   {"failed_commits", rec.failed_commits},
                   {"commits", rec.commits},
                   {"durable_commits", rec.durable_commits},
                   {"commit_p50_ms", in_ms(rec.commit_times.percentile(0.5))},
                   {"commit_p99_ms", in_ms(rec.commit_times.percentile(0.99))},
                   {"commit_max_ms", in_ms(rec.commit_times.max())},
                   {"failing", rec.failing},
                   {"last_error", without_server_paths(rec.last_error, app.config)},
                   {"last_error_at", rec.last_error_at ? json(utc_text(*rec.last_error_at)) : json(nullptr)}};
  if (app.runs != nullptr) {
    recorder["trials_ended"] = app.runs->trials_ended();
    recorder["trials_durable"] = app.runs->trials_durable();
  }
  return reply(http::status::ok, json{{"status", "ok"},
                                      {"version", version_string},
                                      {"uptime_s", uptime},
                                      {"sessions_active", app.sessions.active_count()},
                                      {"database", recorder_ok ? "ok" : "degraded"},
                                      {"recorder", recorder}});
}

ApiResponse get_version(const RouteCall&, AppContext& app) {
  return reply(http::status::ok, json{{"name", "leadtime"},
                                      {"version", version_string},
                                      {"protocol_version", wire::protocol_version},
                                      {"schema_version", app.schema_version}});
}

ApiResponse get_world(const RouteCall&, AppContext& app) {
  if (app.world == nullptr) {
    return api_error(http::status::not_found, "no world map is loaded (start the server with --map FILE)");
  }
  return reply(http::status::ok, app.world->scene());
}

namespace {

// A session as the API shows it to anyone: a study trial's state and number,
// never its subject (the code and stereo settings go to the session's
// consoles alone).
json without_subject(json session) {
  if (auto trial = session.find("trial"); trial != session.end() && trial->is_object()) trial->erase("subject");
  return session;
}

}  // namespace

ApiResponse list_sessions(const RouteCall&, AppContext& app) {
  json list = app.sessions.list_json();
  for (json& s : list["sessions"]) s = without_subject(std::move(s));
  return reply(http::status::ok, std::move(list));
}

ApiResponse create_session(const RouteCall& call, AppContext& app) {
  const json j = call.json();
  std::string name;
  Endpoint agent = app.config.agent;
  try {
    JsonFields f(j, "");
    name = f.text("name", 200).value_or("");
    if (const auto a = f.text("agent", 255)) agent = parse_endpoint(*a, "field 'agent'");
    f.finish();
  } catch (const Error& e) {
    return api_error(http::status::bad_request, e.what());
  }
  auto created = app.sessions.create(name, agent);
  if (!created.conflict.empty()) return api_error(http::status::conflict, created.conflict);
  if (!created.session) return api_error(http::status::bad_request, "field 'agent': " + created.failure);
  const SessionInfo& info = created.session->info();
  json made = without_subject(*app.sessions.session_json(info.id));
  // Only its maker learns the join token: it operates the session.
  made["join_token"] = info.join_token;
  made["join_url"] = join_url(info.id, info.join_token);
  return reply(http::status::created, std::move(made));
}

ApiResponse get_session(const RouteCall& call, AppContext& app) {
  auto j = app.sessions.session_json(call.id);
  if (!j) return api_error(http::status::not_found, "no session " + std::to_string(call.id));
  return reply(http::status::ok, without_subject(*std::move(j)));
}

ApiResponse end_session(const RouteCall& call, AppContext& app) {
  (void)app.sessions.end(call.id);  // false for one that has ended already: its record is the answer
  return get_session(call, app);
}

ApiResponse request_throw(const RouteCall& call, AppContext& app) {
  const auto session = app.sessions.find_active(call.id);
  if (!session) {
    if (!app.sessions.session_json(call.id))
      return api_error(http::status::not_found, "no session " + std::to_string(call.id));
    return api_error(http::status::conflict, "session " + std::to_string(call.id) + " has ended");
  }
  const ThrowAdmission admitted = session->request_throw();
  if (!admitted) return api_error(http::status::conflict, admitted.message());
  return reply(http::status::accepted, json{{"throw_number", admitted.value()}});
}

}  // namespace leadtime::server
