#pragma once

// The parts of the server a route needs, or the Refusal (503) saying this
// server runs without it (a test's AppContext may leave a part out).

#include "server/http/app_context.hpp"

namespace leadtime::server {

[[nodiscard]] storage::Database& database(AppContext& app);
[[nodiscard]] experiments::StudyRepository& study_repository(AppContext& app);
[[nodiscard]] experiments::ScheduleRepository& schedule_repository(AppContext& app);
[[nodiscard]] exports::ExportJobs& export_jobs(AppContext& app);
[[nodiscard]] AccessTokens& access_tokens(AppContext& app);

}  // namespace leadtime::server
