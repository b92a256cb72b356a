#include "server/http/export_routes.hpp"

#include <limits>
#include <nlohmann/json.hpp>
#include <string>

#include "server/config/json_fields.hpp"
#include "server/export/export_jobs.hpp"
#include "server/http/app_parts.hpp"
#include "shared/core/error.hpp"

namespace leadtime::server {

namespace http = boost::beast::http;
using exports::ExportError;
using exports::ExportJobs;
using nlohmann::json;

namespace {

// {"scope": "study" | "study_session" | "trial", "id": N, "format": "csv" | "jsonl" (csv when left out)}.
exports::ExportRequest parse_request(const json& j) {
  if (!j.is_object()) throw Error("the body must be a JSON object with fields 'scope', 'id' and 'format'");
  JsonFields f(j, "");
  exports::ExportRequest r;
  const std::string scope = f.required_text("scope", 64);
  const auto parsed_scope = exports::parse_scope(scope);
  if (!parsed_scope) f.fail("scope", "must be \"study\", \"study_session\" or \"trial\"");
  r.scope = *parsed_scope;
  r.id = f.required_integer("id", 1, std::numeric_limits<std::int64_t>::max());
  if (const auto format = f.text("format", 64)) {
    const auto parsed_format = exports::parse_format(*format);
    if (!parsed_format) f.fail("format", "must be \"csv\" or \"jsonl\"");
    r.format = *parsed_format;
  }
  f.finish();
  return r;
}

}  // namespace

ApiResponse list_exports(const RouteCall&, AppContext& app) {
  return reply(http::status::ok, export_jobs(app).list_json());
}

ApiResponse start_export(const RouteCall& call, AppContext& app) {
  ExportJobs& jobs = export_jobs(app);
  exports::ExportRequest request;
  try {
    request = parse_request(call.json());
  } catch (const Error& e) {
    return api_error(http::status::bad_request, e.what());
  }
  try {
    return reply(http::status::accepted, jobs.start(request));
  } catch (const ExportError& e) {
    return api_error(
        e.kind() == ExportError::Kind::not_found ? http::status::not_found : http::status::service_unavailable,
        e.what());
  }
}

ApiResponse get_export(const RouteCall& call, AppContext& app) {
  auto view = export_jobs(app).job_json(call.id);
  if (!view) return api_error(http::status::not_found, "no export " + std::to_string(call.id));
  return reply(http::status::ok, *std::move(view));
}

ApiResponse get_export_file(const RouteCall& call, AppContext& app) {
  const std::int64_t id = call.id;
  const ExportJobs::File f = export_jobs(app).file(id);
  switch (f.state) {
    case ExportJobs::FileState::unknown:
      return api_error(http::status::not_found, "no export " + std::to_string(id));
    case ExportJobs::FileState::running:
      return api_error(http::status::conflict, "export " + std::to_string(id) + " is still running");
    case ExportJobs::FileState::failed:
      return api_error(http::status::gone, "export " + std::to_string(id) + " failed: " + f.error);
    case ExportJobs::FileState::ready:
      break;
  }
  ApiResponse r = reply(http::status::ok, json());
  r.file = FileReply{f.path, "application/zip", f.download_name};
  return r;
}

}  // namespace leadtime::server
