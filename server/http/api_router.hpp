#pragma once

// The JSON API under /api: one function from a request to a status and a body.

#include <boost/beast/http/status.hpp>
#include <boost/beast/http/verb.hpp>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>

#include "server/experiments/analysis_filter.hpp"
#include "server/http/app_context.hpp"

namespace leadtime::server {

// A file on disk sent as the response's body instead of JSON (an export).
struct FileReply {
  std::filesystem::path path;
  std::string content_type;
  std::string download_name;  // Content-Disposition: attachment; filename="…"
};

struct ApiResponse {
  boost::beast::http::status status = boost::beast::http::status::ok;
  nlohmann::json body;
  std::string allow;  // methods allowed, for 405
  std::optional<FileReply> file = std::nullopt;
  // Set instead of a body: the answer comes from the analysis worker
  // (app.analyses) once computed, off the io thread.
  std::optional<experiments::AnalysisRequest> analyses = std::nullopt;
};

// {"error": message} with `status`; 405 naming the methods allowed (and Allow).
[[nodiscard]] ApiResponse api_error(boost::beast::http::status status, std::string message);
[[nodiscard]] ApiResponse method_not_allowed(boost::beast::http::verb method, std::string_view path, std::string allow);

// `query`: the request target's query, without its '?'.
[[nodiscard]] ApiResponse handle_api(boost::beast::http::verb method, std::string_view path, std::string_view body,
                                     AppContext& app, std::string_view query = {});

// Parses the {id} of /api/sessions/{id} or /ws/sessions/{id}: a positive whole
// number, or nothing.
[[nodiscard]] std::optional<std::int64_t> parse_session_id(std::string_view text) noexcept;

}  // namespace leadtime::server
