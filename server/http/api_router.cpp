#include "server/http/api_router.hpp"

#include "server/http/analysis_routes.hpp"
#include "server/http/export_routes.hpp"
#include "server/http/sample_routes.hpp"
#include "server/http/study_routes.hpp"

#include <charconv>

#include "server/config/json_fields.hpp"
#include "server/experiments/study_runs.hpp"
#include "shared/core/error.hpp"
#include "shared/core/version.hpp"
#include "shared/protocol/wire.hpp"

namespace leadtime::server {

namespace http = boost::beast::http;
using nlohmann::json;

ApiResponse api_error(http::status status, std::string message) {
  return {status, json{{"error", std::move(message)}}, ""};
}

ApiResponse method_not_allowed(http::verb method, std::string_view path, std::string allow) {
  auto r = api_error(http::status::method_not_allowed,
                     std::string(http::to_string(method)) + " is not allowed on " + std::string(path) + " (allowed: " +
                         allow + ")");
  r.allow = std::move(allow);
  return r;
}

namespace {

ApiResponse error(http::status status, std::string message) { return api_error(status, std::move(message)); }

ApiResponse health(AppContext& app) {
  const double uptime = std::chrono::duration<double>(std::chrono::steady_clock::now() - app.started).count();
  const auto rec = app.recorder.stats();
  const bool recorder_ok = rec.failed_commits == 0 && rec.dropped == 0;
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
                   {"last_error", rec.last_error}};
  if (app.runs != nullptr) {
    recorder["trials_ended"] = app.runs->trials_ended();
    recorder["trials_durable"] = app.runs->trials_durable();
  }
  return {http::status::ok,
          json{{"status", "ok"},
               {"version", version_string},
               {"uptime_s", uptime},
               {"sessions_active", app.sessions.active_count()},
               {"database", recorder_ok ? "ok" : "degraded"},
               {"recorder", recorder}},
          ""};
}

ApiResponse version(AppContext& app) {
  return {http::status::ok,
          json{{"name", "leadtime"},
               {"version", version_string},
               {"protocol_version", wire::protocol_version},
               {"schema_version", app.schema_version}},
          ""};
}

ApiResponse create_session(std::string_view body, AppContext& app) {
  json j = json::object();
  if (body.find_first_not_of(" \t\r\n") != std::string_view::npos) {
    try {
      j = json::parse(body);
    } catch (const json::exception& e) {
      // Also a number JSON allows but a double cannot hold (1e400).
      return error(http::status::bad_request, std::string("malformed JSON body: ") + e.what());
    }
  }
  std::string name;
  Endpoint agent = app.config.agent;
  try {
    JsonFields f(j, "");
    name = f.text("name", 200).value_or("");
    if (const auto a = f.text("agent", 255)) agent = parse_endpoint(*a, "field 'agent'");
    f.finish();
  } catch (const Error& e) {
    return error(http::status::bad_request, e.what());
  }
  auto created = app.sessions.create(name, agent);
  if (!created.conflict.empty()) return error(http::status::conflict, created.conflict);
  if (!created.session) return error(http::status::bad_request, "field 'agent': " + created.failure);
  const SessionInfo& info = created.session->info();
  json made = *app.sessions.session_json(info.id);
  // Only its maker learns the join token: it operates the session.
  made["join_token"] = info.join_token;
  made["join_url"] = "/?session=" + std::to_string(info.id) + "&token=" + info.join_token;
  return {http::status::created, std::move(made), ""};
}

ApiResponse session_route(http::verb method, std::string_view path, std::string_view id_text, AppContext& app) {
  const auto id = parse_session_id(id_text);
  if (!id) return error(http::status::not_found, "no session '" + std::string(id_text) + "': ids are positive whole numbers");
  if (method != http::verb::get && method != http::verb::delete_) return method_not_allowed(method, path, "GET, DELETE");
  if (method == http::verb::delete_ && !app.sessions.end(*id)) {
    if (!app.sessions.session_json(*id)) return error(http::status::not_found, "no session " + std::to_string(*id));
  }
  auto j = app.sessions.session_json(*id);
  if (!j) return error(http::status::not_found, "no session " + std::to_string(*id));
  return {http::status::ok, *std::move(j), ""};
}

// POST /api/sessions/{id}/throws: the launcher's next throw, in a catching room.
ApiResponse throws_route(http::verb method, std::string_view path, std::string_view id_text, AppContext& app) {
  const auto id = parse_session_id(id_text);
  if (!id) return error(http::status::not_found, "no session '" + std::string(id_text) + "': ids are positive whole numbers");
  if (method != http::verb::post) return method_not_allowed(method, path, "POST");
  const auto session = app.sessions.find_active(*id);
  if (!session) {
    if (!app.sessions.session_json(*id)) return error(http::status::not_found, "no session " + std::to_string(*id));
    return error(http::status::conflict, "session " + std::to_string(*id) + " has ended");
  }
  const ThrowAdmission admitted = session->request_throw();
  if (!admitted) return error(http::status::conflict, admitted.message());
  return {http::status::accepted, json{{"throw_number", admitted.value()}}, ""};
}

}  // namespace

std::optional<std::int64_t> parse_session_id(std::string_view text) noexcept {
  std::int64_t id = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), id);
  if (ec != std::errc{} || end != text.data() + text.size() || id <= 0 || text.front() == '+') return std::nullopt;
  return id;
}

ApiResponse handle_api(http::verb method, std::string_view path, std::string_view body, AppContext& app,
                       std::string_view query) {
  try {
    if (auto samples = handle_sample_api(method, path, query, app)) return std::move(*samples);
    if (path == "/api/health") {
      return method == http::verb::get ? health(app) : method_not_allowed(method, path, "GET");
    }
    if (path == "/api/version") {
      return method == http::verb::get ? version(app) : method_not_allowed(method, path, "GET");
    }
    if (path == "/api/sessions") {
      if (method == http::verb::get) return {http::status::ok, app.sessions.list_json(), ""};
      if (method == http::verb::post) return create_session(body, app);
      return method_not_allowed(method, path, "GET, POST");
    }
    if (path == "/api/world") {
      if (method != http::verb::get) return method_not_allowed(method, path, "GET");
      if (app.world == nullptr) {
        return error(http::status::not_found, "no world map is loaded (start the server with --map FILE)");
      }
      return {http::status::ok, app.world->scene(), ""};
    }
    if (auto analyses = handle_analysis_api(method, path, query, app)) return std::move(*analyses);
    if (auto study = handle_study_api(method, path, body, app)) return std::move(*study);
    if (auto exported = handle_export_api(method, path, body, app)) return std::move(*exported);
    constexpr std::string_view sessions_prefix = "/api/sessions/";
    constexpr std::string_view throws_suffix = "/throws";
    if (path.starts_with(sessions_prefix) && path.size() > sessions_prefix.size()) {
      const std::string_view rest = path.substr(sessions_prefix.size());
      const auto slash = rest.find('/');
      if (slash == std::string_view::npos) return session_route(method, path, rest, app);
      if (rest.substr(slash) == throws_suffix) return throws_route(method, path, rest.substr(0, slash), app);
    }
    return error(http::status::not_found,
                 "no route for " + std::string(http::to_string(method)) + " " + std::string(path));
  } catch (const Error& e) {
    return error(http::status::internal_server_error, e.what());
  }
}

}  // namespace leadtime::server
