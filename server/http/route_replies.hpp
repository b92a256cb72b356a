#pragma once

// What the read-only routes over recorded data (samples, analyses) answer
// alike: a reply, the 405 of a method other than GET, a query parameter
// refused by name (BadQuery, answered 400), and the study data's refusal.

#include <optional>
#include <string>
#include <string_view>

#include "server/experiments/study_error.hpp"
#include "server/http/api_router.hpp"

namespace leadtime::server {

struct BadQuery {
  std::string message;  // names the parameter
};

inline ApiResponse reply(boost::beast::http::status status, nlohmann::json body) {
  return {status, std::move(body), ""};
}

// 405 naming the method and the path for anything but GET; nothing for GET.
inline std::optional<ApiResponse> refuse_unless_get(boost::beast::http::verb method, std::string_view path) {
  namespace http = boost::beast::http;
  if (method == http::verb::get) return std::nullopt;
  ApiResponse r = reply(http::status::method_not_allowed,
                        nlohmann::json{{"error", std::string(http::to_string(method)) + " is not allowed on " +
                                                     std::string(path) + " (allowed: GET)"}});
  r.allow = "GET";
  return r;
}

inline ApiResponse bad_query(const BadQuery& e) {
  return reply(boost::beast::http::status::bad_request, nlohmann::json{{"error", e.message}});
}

// 404 for a study, subject or trial that does not exist, 400 otherwise.
inline ApiResponse study_refusal(const experiments::StudyError& e) {
  namespace http = boost::beast::http;
  return reply(e.kind() == experiments::StudyError::Kind::not_found ? http::status::not_found : http::status::bad_request,
               nlohmann::json{{"error", e.what()}});
}

}  // namespace leadtime::server
