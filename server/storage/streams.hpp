#pragma once

// The recorded streams as the samples route serves them
// (GET /api/{sessions,trials}/{id}/samples): each stream's descriptor
// (stream_catalog.hpp) gives its table, its time column and what it holds;
// a trial's time range (trials.started_at_ns … ended_at_ns, server clock)
// selects rows by the time column.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <string_view>

#include "server/storage/database.hpp"
#include "server/storage/stream_catalog.hpp"

namespace leadtime::storage {

using Stream = TableSpec;

// Every recorded stream, in the order the route lists them.
[[nodiscard]] std::span<const Stream> recorded_streams() noexcept;
[[nodiscard]] const Stream* find_stream(std::string_view name) noexcept;

struct SampleQuery {
  std::int64_t session_id = 0;
  std::optional<std::int64_t> from_ns;      // inclusive
  std::optional<std::int64_t> after_rowid;  // at from_ns, only rows after this one (from a page's "next")
  std::optional<std::int64_t> to_ns;        // inclusive
  int limit = 1000;
};

// One page of a stream's rows, oldest first: {"stream", "time_column",
// "columns": [...], "rows": [[...], ...], "next": "TIME.ROWID", the cursor
// of the next page (its rows come after that row), or null when this was
// the last}.
[[nodiscard]] nlohmann::json read_samples(Database& db, const Stream& stream, const SampleQuery& q);

}  // namespace leadtime::storage
