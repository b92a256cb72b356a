#pragma once

// The recorded streams (one table each) and the column that places each row
// on the server's clock, so a trial's time range (trials.started_at_ns …
// ended_at_ns, also the server's clock) selects its rows.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <string_view>

#include "server/storage/database.hpp"

namespace leadtime::storage {

struct Stream {
  std::string_view name;         // the table
  std::string_view time_column;  // on the server's clock
  std::string_view what;
};

// Every recorded stream, in a fixed order.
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
