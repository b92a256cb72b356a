#pragma once

// GET /api/studies/{id}/analyses: the thesis's intent analyses over the
// study's recorded catching trials (server/experiments/analysis_report.hpp),
// computed on request.
//   ?subject=CODE     one subject's trials
//   &system=NAME      one system's (a system of the study's blocks)
//   &recorded=true    practice trials too with false

#include "server/http/app_context.hpp"
#include "server/http/route_table.hpp"

namespace leadtime::server {

[[nodiscard]] ApiResponse study_analyses(const RouteCall& call, AppContext& app);

}  // namespace leadtime::server
