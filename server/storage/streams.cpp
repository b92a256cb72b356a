#include "server/storage/streams.hpp"

#include <sqlite3.h>

#include <array>
#include <limits>
#include <string>

#include "server/storage/stream_catalog_tables.hpp"

namespace leadtime::storage {

namespace {

using nlohmann::json;

// The route lists the streams along the data path: the operator's hand and
// inputs, what the server sent, what came back, then the session's events.
constexpr std::array<Stream, std::size(catalog::all_tables) - catalog::session_table_count> streams{
    catalog::haptic_samples, catalog::operator_inputs, catalog::commands,       catalog::odometry,
    catalog::localizations,  catalog::ground_truth,    catalog::time_exchanges, catalog::arm_commands,
    catalog::arm_targets,    catalog::arm_states,      catalog::ball_estimates, catalog::events,
};

// Each of the catalog's streams once: a stream added there is listed here too.
constexpr bool lists_every_stream_once() {
  for (std::size_t i = catalog::session_table_count; i < std::size(catalog::all_tables); ++i) {
    int found = 0;
    for (const Stream& s : streams) found += s.name == catalog::all_tables[i].name ? 1 : 0;
    if (found != 1) return false;
  }
  return true;
}
static_assert(lists_every_stream_once(), "the samples route's list and the catalog's streams differ");

json cell(const Statement& s, int i) {
  switch (s.column_type(i)) {
    case SQLITE_INTEGER:
      return s.column_int(i);
    case SQLITE_FLOAT:
      return s.column_double(i);
    case SQLITE_TEXT:
      return s.column_text(i);
    default:
      return nullptr;  // a blob (none is recorded) or null
  }
}

}  // namespace

std::span<const Stream> recorded_streams() noexcept {
  return streams;
}

const Stream* find_stream(std::string_view name) noexcept {
  for (const Stream& s : streams) {
    if (s.name == name) return &s;
  }
  return nullptr;
}

json read_samples(Database& db, const Stream& stream, const SampleQuery& q) {
  const std::string t(stream.time_column);
  // Keyset paging on (time, rowid): a page ends after a row, the next starts
  // just past it, and rows sharing a time stamp are never lost between pages.
  const std::string sql = "SELECT " + column_list(stream) + ", rowid FROM " + std::string(stream.name) +
                          " WHERE session_id = ?1 AND (" + t + " > ?2 OR (" + t + " = ?2 AND rowid > ?3)) AND " + t +
                          " <= ?4 ORDER BY " + t + ", rowid LIMIT ?5";
  Statement s(db, sql);
  s.bind(1, q.session_id)
      .bind(2, q.from_ns.value_or(std::numeric_limits<std::int64_t>::min()))
      .bind(3, q.after_rowid.value_or(std::numeric_limits<std::int64_t>::min()))
      .bind(4, q.to_ns.value_or(std::numeric_limits<std::int64_t>::max()))
      .bind(5, static_cast<std::int64_t>(q.limit) + 1);
  json columns = json::array();
  json rows = json::array();
  int time_index = -1;
  int fields = 0;
  json next = nullptr;
  std::int64_t last_time = 0, last_rowid = 0;
  while (s.step()) {
    if (fields == 0) {
      fields = s.column_count() - 1;  // the last is the rowid
      for (int i = 0; i < fields; ++i) {
        columns.push_back(s.column_name(i));
        if (s.column_name(i) == t) time_index = i;
      }
    }
    if (static_cast<int>(rows.size()) == q.limit) {
      // A string: a JSON number cannot carry 19 digits to every client.
      next = std::to_string(last_time) + "." + std::to_string(last_rowid);
      break;
    }
    json row = json::array();
    for (int i = 0; i < fields; ++i) row.push_back(cell(s, i));
    rows.push_back(std::move(row));
    last_time = s.column_int(time_index);
    last_rowid = s.column_int(fields);
  }
  if (columns.empty()) {
    // No rows: the columns still come from the descriptor.
    for (const ColumnSpec& c : stream.columns) columns.push_back(c.name);
  }
  return json{{"stream", stream.name},
              {"time_column", stream.time_column},
              {"columns", columns},
              {"rows", rows},
              {"next", next}};
}

}  // namespace leadtime::storage
