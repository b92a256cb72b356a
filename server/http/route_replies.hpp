#pragma once

// What a route answers, and the one set of helpers every route answers
// with: a status and a JSON body, an {"error": …} refusal, the 405 naming
// the methods allowed, and a request body read as JSON.

#include <boost/beast/http/status.hpp>
#include <boost/beast/http/verb.hpp>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

#include "server/experiments/analysis_filter.hpp"

namespace leadtime::server {

namespace experiments {
class StudyError;
}  // namespace experiments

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

// Thrown by a handler that refuses a request (a bad query parameter or body,
// a part the server lacks): answered {"error": message} with `status`.
class Refusal : public std::runtime_error {
 public:
  Refusal(boost::beast::http::status status, const std::string& message)
      : std::runtime_error(message), status_(status) {}
  [[nodiscard]] boost::beast::http::status status() const noexcept { return status_; }

 private:
  boost::beast::http::status status_;
};

// The Refusal (400) of a request's query parameter or body field; `message` names it.
[[nodiscard]] Refusal bad_request(const std::string& message);

// `body` with `status`.
[[nodiscard]] ApiResponse reply(boost::beast::http::status status, nlohmann::json body);
// {"error": message} with `status`.
[[nodiscard]] ApiResponse api_error(boost::beast::http::status status, std::string message);
// 405 naming the method, the path and the methods allowed (also in Allow).
[[nodiscard]] ApiResponse method_not_allowed(boost::beast::http::verb method, std::string_view path, std::string allow);
// A study store's refusal: 404 for what does not exist, 409 for what its
// state forbids, 400 otherwise.
[[nodiscard]] ApiResponse study_refusal(const experiments::StudyError& e);

// A request body as JSON: an empty one is {}; a malformed one (or a number a
// double cannot hold, 1e400) is a Refusal (400) saying so.
[[nodiscard]] nlohmann::json json_body(std::string_view body);

}  // namespace leadtime::server
