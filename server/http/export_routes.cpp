#include "server/http/export_routes.hpp"

#include <limits>
#include <nlohmann/json.hpp>
#include <string>

#include "server/config/json_fields.hpp"
#include "server/export/export_jobs.hpp"
#include "shared/core/error.hpp"

namespace leadtime::server {

namespace http = boost::beast::http;
using exports::ExportError;
using exports::ExportJobs;
using nlohmann::json;

namespace {

// {"scope": "study" | "study_session" | "trial", "id": N, "format": "csv" | "jsonl" (csv when left out)}.
exports::ExportRequest parse_request(std::string_view body) {
  json j;
  try {
    j = json::parse(body);
  } catch (const json::exception& e) {
    throw Error(std::string("malformed JSON body: ") + e.what());
  }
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

ApiResponse start(std::string_view body, ExportJobs& jobs) {
  exports::ExportRequest request;
  try {
    request = parse_request(body);
  } catch (const Error& e) {
    return api_error(http::status::bad_request, e.what());
  }
  try {
    return {http::status::accepted, jobs.start(request), ""};
  } catch (const ExportError& e) {
    return api_error(
        e.kind() == ExportError::Kind::not_found ? http::status::not_found : http::status::service_unavailable,
        e.what());
  }
}

ApiResponse download(std::int64_t id, ExportJobs& jobs) {
  const ExportJobs::File f = jobs.file(id);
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
  ApiResponse r{http::status::ok, json(), ""};
  r.file = FileReply{f.path, "application/zip", f.download_name};
  return r;
}

}  // namespace

std::optional<ApiResponse> handle_export_api(http::verb method, std::string_view path, std::string_view body,
                                             AppContext& app) {
  constexpr std::string_view root = "/api/exports";
  if (path != root && !path.starts_with("/api/exports/")) return std::nullopt;
  if (app.exports == nullptr) {
    return api_error(http::status::service_unavailable, "exports are not available on this server");
  }
  ExportJobs& jobs = *app.exports;
  if (path == root) {
    if (method == http::verb::get) return ApiResponse{http::status::ok, jobs.list_json(), ""};
    if (method == http::verb::post) return start(body, jobs);
    return method_not_allowed(method, path, "GET, POST");
  }
  std::string_view rest = path.substr(root.size() + 1);
  constexpr std::string_view file_suffix = "/file";
  const bool file = rest.ends_with(file_suffix);
  if (file) rest.remove_suffix(file_suffix.size());
  const auto id = parse_session_id(rest);
  if (!id) return api_error(http::status::not_found, "no route for " + std::string(path));
  if (method != http::verb::get) return method_not_allowed(method, path, "GET");
  if (file) return download(*id, jobs);
  auto view = jobs.job_json(*id);
  if (!view) return api_error(http::status::not_found, "no export " + std::to_string(*id));
  return ApiResponse{http::status::ok, *std::move(view), ""};
}

}  // namespace leadtime::server
