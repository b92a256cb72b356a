#pragma once

// GET /api/trials/{id}/samples and GET /api/sessions/{id}/samples: the
// recorded streams, a page at a time (server/storage/streams.hpp).
//   ?stream=NAME          which stream; without it, the streams and their row counts
//   &from_ns=&to_ns=      a time range on the server's clock (a trial's is its own)
//   &after=               a page's "next" (TIME.ROWID), to go on where it stopped
//   &limit=               rows per page, 1–10000 (1000)

#include "server/http/app_context.hpp"
#include "server/http/route_table.hpp"

namespace leadtime::server {

[[nodiscard]] ApiResponse trial_samples(const RouteCall& call, AppContext& app);
[[nodiscard]] ApiResponse session_samples(const RouteCall& call, AppContext& app);

}  // namespace leadtime::server
