#pragma once

// The studies and subjects part of the JSON API (docs/protocols.md, README
// "API"): protocols, studies, subjects, a subject's identity kept apart.

#include <boost/beast/http/verb.hpp>
#include <optional>
#include <string_view>

#include "server/http/api_router.hpp"
#include "server/http/app_context.hpp"

namespace leadtime::server {

// The response for a path under /api/protocols, /api/studies or
// /api/subjects; nothing for any other path.
[[nodiscard]] std::optional<ApiResponse> handle_study_api(boost::beast::http::verb method, std::string_view path,
                                                          std::string_view body, AppContext& app);

}  // namespace leadtime::server
