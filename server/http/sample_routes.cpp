#include "server/http/sample_routes.hpp"

#include <charconv>
#include <limits>
#include <string>

#include "server/experiments/schedule_repository.hpp"
#include "server/http/app_parts.hpp"
#include "server/storage/streams.hpp"

namespace leadtime::server {

namespace http = boost::beast::http;
using nlohmann::json;

namespace {

ApiResponse respond(http::status status, json body) { return reply(status, std::move(body)); }

std::optional<std::int64_t> integer_parameter(const Query& query, std::string_view name, std::int64_t lo,
                                              std::int64_t hi) {
  const auto text = query.value(name);
  if (!text) return std::nullopt;
  std::int64_t v = 0;
  const auto [end, ec] = std::from_chars(text->data(), text->data() + text->size(), v);
  if (text->empty() || ec != std::errc{} || end != text->data() + text->size() || v < lo || v > hi) {
    throw bad_request("query parameter '" + std::string(name) + "' must be a whole number from " + std::to_string(lo) +
                      " to " + std::to_string(hi) + ", not '" + *text + "'");
  }
  return v;
}

json stream_names() {
  json names = json::array();
  for (const auto& s : storage::recorded_streams()) names.push_back(s.name);
  return names;
}

// The streams of a session within [from, to], with how many rows each has there.
json stream_list(storage::Database& db, std::int64_t session_id, std::optional<std::int64_t> from,
                 std::optional<std::int64_t> to) {
  json list = json::array();
  for (const auto& s : storage::recorded_streams()) {
    const std::string t(s.time_column);
    storage::Statement count(db, "SELECT count(*) FROM " + std::string(s.name) + " WHERE session_id = ? AND " + t +
                                     " BETWEEN ? AND ?");
    count.bind(1, session_id)
        .bind(2, from.value_or(std::numeric_limits<std::int64_t>::min()))
        .bind(3, to.value_or(std::numeric_limits<std::int64_t>::max()));
    const std::int64_t n = count.step() ? count.column_int(0) : 0;
    list.push_back(json{{"name", s.name}, {"time_column", s.time_column}, {"what", s.what}, {"rows", n}});
  }
  return json{{"streams", list}};
}

ApiResponse samples(const Query& query, storage::Database& db, std::int64_t session_id, std::optional<std::int64_t> lo,
                    std::optional<std::int64_t> hi, json about) {
  constexpr std::int64_t any = std::numeric_limits<std::int64_t>::max();
  storage::SampleQuery q;
  q.session_id = session_id;
  q.from_ns = integer_parameter(query, "from_ns", -any, any);
  q.to_ns = integer_parameter(query, "to_ns", -any, any);
  q.limit = static_cast<int>(integer_parameter(query, "limit", 1, 10000).value_or(1000));
  if (const auto after = query.value("after")) {
    // A page's "next": TIME.ROWID, the last row of that page.
    const auto dot = after->find('.');
    const auto part = [&](std::string_view text) -> std::optional<std::int64_t> {
      std::int64_t v = 0;
      const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
      if (text.empty() || ec != std::errc{} || end != text.data() + text.size()) return std::nullopt;
      return v;
    };
    const auto time = dot == std::string_view::npos ? std::nullopt : part(after->substr(0, dot));
    const auto row = dot == std::string_view::npos ? std::nullopt : part(after->substr(dot + 1));
    if (!time || !row) {
      throw bad_request("query parameter 'after' must be a page's \"next\" (TIME.ROWID), not '" + *after + "'");
    }
    if (q.from_ns && *q.from_ns > *time) throw bad_request("query parameters 'after' and 'from_ns' disagree: give one");
    q.from_ns = time;
    q.after_rowid = row;
  }
  // The asked-for range within the trial's own.
  if (lo && (!q.from_ns || *q.from_ns < *lo)) {
    q.from_ns = lo;
    q.after_rowid.reset();
  }
  if (hi && (!q.to_ns || *q.to_ns > *hi)) q.to_ns = hi;
  const auto stream_name = query.value("stream");
  json out;
  if (!stream_name) {
    out = stream_list(db, session_id, q.from_ns, q.to_ns);
  } else {
    const storage::Stream* stream = storage::find_stream(*stream_name);
    if (stream == nullptr) {
      throw bad_request("query parameter 'stream': no stream '" + *stream_name +
                        "' (streams: " + stream_names().dump() + ")");
    }
    out = storage::read_samples(db, *stream, q);
  }
  out.update(about);
  return respond(http::status::ok, std::move(out));
}

}  // namespace

ApiResponse session_samples(const RouteCall& call, AppContext& app) {
  storage::Database& db = database(app);
  const std::int64_t session_id = call.id;
  if (!app.sessions.session_json(session_id)) {
    return respond(http::status::not_found, json{{"error", "no session " + std::to_string(session_id)}});
  }
  return samples(call.query, db, session_id, std::nullopt, std::nullopt, json{{"session_id", session_id}});
}

ApiResponse trial_samples(const RouteCall& call, AppContext& app) {
  storage::Database& db = database(app);
  const std::int64_t trial_id = call.id;
  const experiments::Trial trial = schedule_repository(app).trial(trial_id);
  if (!trial.started_at || !trial.session_id) {
    return respond(http::status::conflict,
                   json{{"error", "trial " + std::to_string(trial_id) + " is " +
                                      std::string(experiments::name_of(trial.state)) +
                                      ": it has not run, so nothing was recorded for it"}});
  }
  const std::int64_t live = *trial.session_id;  // the session it ran in
  const std::optional<std::int64_t> end = trial.ended_at ? std::optional(trial.ended_at->count()) : std::nullopt;
  return samples(call.query, db, live, trial.started_at->count(), end,
                 json{{"trial_id", trial_id},
                      {"session_id", live},
                      {"started_at_ns", trial.started_at->count()},
                      {"ended_at_ns", end ? json(*end) : json(nullptr)}});
}

}  // namespace leadtime::server
