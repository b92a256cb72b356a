#include "server/http/analysis_routes.hpp"

#include <algorithm>
#include <string>

#include "server/experiments/analysis_report.hpp"
#include "server/experiments/study_repository.hpp"

namespace leadtime::server {

namespace http = boost::beast::http;
using nlohmann::json;

namespace {

// `value` when the study has a block with it in `column` (system or
// interface); otherwise the 400 naming the parameter and the values it has.
std::string block_column_value(storage::Database& db, std::int64_t study_id, const std::string& column,
                               const std::string& value) {
  storage::Statement q(db, "SELECT group_concat(v, ', ') FROM (SELECT DISTINCT b." + column +
                               " AS v FROM blocks b JOIN study_sessions ss ON ss.id = b.study_session_id WHERE "
                               "ss.study_id = ? ORDER BY v)");
  q.bind(1, study_id);
  const std::string values = q.step() && !q.column_is_null(0) ? q.column_text(0) : "";
  bool known = false;
  for (std::size_t at = 0; at <= values.size();) {
    const std::size_t comma = std::min(values.find(", ", at), values.size());
    known = known || values.substr(at, comma - at) == value;
    at = comma + 2;
  }
  if (!known || value.empty()) {
    throw bad_request("query parameter '" + column + "': study " + std::to_string(study_id) + " has no block of " +
                      column + " '" + value + "'" +
                      (values.empty() ? " (it has no blocks yet)" : " (its " + column + "s: " + values + ")"));
  }
  return value;
}

experiments::AnalysisFilter parse_filter(const Query& query, storage::Database& db, std::int64_t study_id) {
  experiments::AnalysisFilter f;
  for (const Query::Parameter& p : query.parameters()) {
    const std::string& key = p.name;
    const std::string& value = Query::value_of(p);
    if (key == "token" || key == "observe") continue;  // access (docs/access.md)
    if (key == "subject") {
      storage::Statement q(db, "SELECT 1 FROM subjects WHERE study_id = ? AND code = ?");
      q.bind(1, study_id).bind(2, std::string_view(value));
      if (!q.step())
        throw bad_request("query parameter 'subject': study " + std::to_string(study_id) + " has no subject '" + value +
                          "'");
      f.subject_code = value;
    } else if (key == "system") {
      f.system = block_column_value(db, study_id, "system", value);
    } else if (key == "interface") {
      f.interface = block_column_value(db, study_id, "interface", value);
    } else if (key == "recorded") {
      if (value != "true" && value != "false")
        throw bad_request("query parameter 'recorded' must be true or false, not '" + value + "'");
      f.recorded_only = value == "true";
    } else {
      throw bad_request("unknown query parameter '" + key + "' (known: subject, system, interface, recorded)");
    }
  }
  return f;
}

}  // namespace

ApiResponse study_analyses(const RouteCall& call, AppContext& app) {
  if (app.db == nullptr || app.studies == nullptr || app.analyses == nullptr)
    throw Refusal(http::status::service_unavailable, "studies are not available on this server");
  app.studies->require_study(call.id, false);  // 404 for none
  ApiResponse later;                               // answered by the analysis worker
  later.analyses = experiments::AnalysisRequest{call.id, parse_filter(call.query, *app.db, call.id)};
  return later;
}

}  // namespace leadtime::server
