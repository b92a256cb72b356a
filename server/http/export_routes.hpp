#pragma once

// The exports part of the JSON API (docs/export.md): start an export of a
// study, study session or trial, follow its progress, download its zip.

#include <boost/beast/http/verb.hpp>
#include <optional>
#include <string_view>

#include "server/http/api_router.hpp"
#include "server/http/app_context.hpp"

namespace leadtime::server {

// The response for a path under /api/exports; nothing for any other path.
[[nodiscard]] std::optional<ApiResponse> handle_export_api(boost::beast::http::verb method, std::string_view path,
                                                           std::string_view body, AppContext& app);

}  // namespace leadtime::server
