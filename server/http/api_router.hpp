#pragma once

// The JSON API under /api: one function from a request to a status and a body.

#include <boost/beast/http/status.hpp>
#include <boost/beast/http/verb.hpp>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "server/http/app_context.hpp"

namespace leadtime::server {

struct ApiResponse {
  boost::beast::http::status status = boost::beast::http::status::ok;
  nlohmann::json body;
  std::string allow;  // methods allowed, for 405
  bool needs_token = false;  // a 401: asks for a Bearer token (WWW-Authenticate)
};

// `query`: the request target's query, without its '?'.
[[nodiscard]] ApiResponse handle_api(boost::beast::http::verb method, std::string_view path, std::string_view body,
                                     AppContext& app, std::string_view query = {});

// Parses the {id} of /api/sessions/{id} or /ws/sessions/{id}: a positive whole
// number, or nothing.
[[nodiscard]] std::optional<std::int64_t> parse_session_id(std::string_view text) noexcept;

}  // namespace leadtime::server
