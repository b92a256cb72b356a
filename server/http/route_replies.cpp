#include "server/http/route_replies.hpp"

#include "server/experiments/study_error.hpp"

namespace leadtime::server {

namespace http = boost::beast::http;
using nlohmann::json;

Refusal bad_request(const std::string& message) {
  return Refusal(http::status::bad_request, message);
}

ApiResponse reply(http::status status, json body) {
  return {status, std::move(body), ""};
}

ApiResponse api_error(http::status status, std::string message) {
  return reply(status, json{{"error", std::move(message)}});
}

ApiResponse method_not_allowed(http::verb method, std::string_view path, std::string allow) {
  auto r = api_error(http::status::method_not_allowed, std::string(http::to_string(method)) + " is not allowed on " +
                                                           std::string(path) + " (allowed: " + allow + ")");
  r.allow = std::move(allow);
  return r;
}

ApiResponse study_refusal(const experiments::StudyError& e) {
  using Kind = experiments::StudyError::Kind;
  const http::status status = e.kind() == Kind::not_found     ? http::status::not_found
                              : e.kind() == Kind::conflict    ? http::status::conflict
                              : e.kind() == Kind::unavailable ? http::status::service_unavailable
                                                              : http::status::bad_request;
  return api_error(status, e.what());
}

json json_body(std::string_view body) {
  if (body.find_first_not_of(" \t\r\n") == std::string_view::npos) return json::object();
  try {
    return json::parse(body);
  } catch (const json::exception& e) {
    throw bad_request(std::string("malformed JSON body: ") + e.what());
  }
}

}  // namespace leadtime::server
