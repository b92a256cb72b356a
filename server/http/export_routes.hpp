#pragma once

// The exports part of the JSON API (docs/export.md): start an export of a
// study, study session or trial, follow its progress, download its zip.

#include "server/http/app_context.hpp"
#include "server/http/route_table.hpp"

namespace leadtime::server {

[[nodiscard]] ApiResponse list_exports(const RouteCall& call, AppContext& app);
// Body {"scope": "study" | "study_session" | "trial", "id": N, "format": "csv" | "jsonl"}.
[[nodiscard]] ApiResponse start_export(const RouteCall& call, AppContext& app);
[[nodiscard]] ApiResponse get_export(const RouteCall& call, AppContext& app);
// The finished export's zip, sent as a file.
[[nodiscard]] ApiResponse get_export_file(const RouteCall& call, AppContext& app);

}  // namespace leadtime::server
