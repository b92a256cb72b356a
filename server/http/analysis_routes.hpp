#pragma once

// GET /api/studies/{id}/analyses: the thesis's intent analyses over the
// study's recorded catching trials (server/experiments/analysis_report.hpp),
// computed on request.
//   ?subject=CODE     one subject's trials
//   &system=NAME      one system's (a system of the study's blocks)
//   &recorded=true    practice trials too with false

#include <boost/beast/http/verb.hpp>
#include <optional>
#include <string_view>

#include "server/http/api_router.hpp"

namespace leadtime::server {

[[nodiscard]] std::optional<ApiResponse> handle_analysis_api(boost::beast::http::verb method, std::string_view path,
                                                             std::string_view query, AppContext& app);

}  // namespace leadtime::server
