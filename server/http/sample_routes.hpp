#pragma once

// GET /api/trials/{id}/samples and GET /api/sessions/{id}/samples: the
// recorded streams, a page at a time (server/storage/streams.hpp).
//   ?stream=NAME          which stream; without it, the streams and their row counts
//   &from_ns=&to_ns=      a time range on the server's clock (a trial's is its own)
//   &after=               a page's "next" (TIME.ROWID), to go on where it stopped
//   &limit=               rows per page, 1–10000 (1000)

#include <boost/beast/http/verb.hpp>
#include <optional>
#include <string_view>

#include "server/http/api_router.hpp"

namespace leadtime::server {

[[nodiscard]] std::optional<ApiResponse> handle_sample_api(boost::beast::http::verb method, std::string_view path,
                                                           std::string_view query, AppContext& app);

}  // namespace leadtime::server
