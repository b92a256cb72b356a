#include "server/http/analysis_routes.hpp"

#include <algorithm>
#include <cctype>
#include <string>

#include "server/experiments/analysis_report.hpp"
#include "server/experiments/study_repository.hpp"
#include "server/http/route_replies.hpp"

namespace leadtime::server {

namespace http = boost::beast::http;
using nlohmann::json;

namespace {

// %XX and '+' decoded; a malformed escape is refused.
std::string decoded(std::string_view name, std::string_view text) {
  std::string out;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '+') {
      out.push_back(' ');
    } else if (text[i] == '%') {
      const auto hex = [](char c) { return std::isxdigit(static_cast<unsigned char>(c)) != 0; };
      if (i + 2 >= text.size() || !hex(text[i + 1]) || !hex(text[i + 2]))
        throw BadQuery{"query parameter '" + std::string(name) + "' has a malformed %-escape"};
      out.push_back(static_cast<char>(std::stoi(std::string(text.substr(i + 1, 2)), nullptr, 16)));
      i += 2;
    } else {
      out.push_back(text[i]);
    }
  }
  return out;
}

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
    throw BadQuery{"query parameter '" + column + "': study " + std::to_string(study_id) + " has no block of " +
                   column + " '" + value + "'" +
                   (values.empty() ? " (it has no blocks yet)" : " (its " + column + "s: " + values + ")")};
  }
  return value;
}

experiments::AnalysisFilter parse_filter(std::string_view query, storage::Database& db, std::int64_t study_id) {
  experiments::AnalysisFilter f;
  std::size_t begin = 0;
  while (begin < query.size()) {
    const std::size_t end = std::min(query.find('&', begin), query.size());
    const std::string_view pair = query.substr(begin, end - begin);
    begin = end + 1;
    if (pair.empty()) continue;
    const std::size_t eq = pair.find('=');
    const std::string_view key = pair.substr(0, eq);
    const std::string value = decoded(key, eq == std::string_view::npos ? std::string_view() : pair.substr(eq + 1));
    if (key == "token" || key == "observe") continue;  // access (docs/access.md)
    if (key == "subject") {
      storage::Statement q(db, "SELECT 1 FROM subjects WHERE study_id = ? AND code = ?");
      q.bind(1, study_id).bind(2, std::string_view(value));
      if (!q.step())
        throw BadQuery{"query parameter 'subject': study " + std::to_string(study_id) + " has no subject '" + value + "'"};
      f.subject_code = value;
    } else if (key == "system") {
      f.system = block_column_value(db, study_id, "system", value);
    } else if (key == "interface") {
      f.interface = block_column_value(db, study_id, "interface", value);
    } else if (key == "recorded") {
      if (value != "true" && value != "false")
        throw BadQuery{"query parameter 'recorded' must be true or false, not '" + value + "'"};
      f.recorded_only = value == "true";
    } else {
      throw BadQuery{"unknown query parameter '" + std::string(key) + "' (known: subject, system, interface, recorded)"};
    }
  }
  return f;
}

}  // namespace

std::optional<ApiResponse> handle_analysis_api(http::verb method, std::string_view path, std::string_view query,
                                               AppContext& app) {
  constexpr std::string_view prefix = "/api/studies/";
  constexpr std::string_view suffix = "/analyses";
  if (!path.starts_with(prefix) || !path.ends_with(suffix) || path.size() <= prefix.size() + suffix.size())
    return std::nullopt;
  const auto id = parse_session_id(path.substr(prefix.size(), path.size() - prefix.size() - suffix.size()));
  if (!id) return std::nullopt;
  if (auto refused = refuse_unless_get(method, path)) return refused;
  if (app.db == nullptr || app.studies == nullptr || app.analyses == nullptr)
    return reply(http::status::service_unavailable, json{{"error", "studies are not available on this server"}});
  try {
    app.studies->require_study(*id, false);  // 404 for none
    ApiResponse later;  // answered by the analysis worker
    later.analyses = experiments::AnalysisRequest{*id, parse_filter(query, *app.db, *id)};
    return later;
  } catch (const BadQuery& e) {
    return bad_query(e);
  } catch (const experiments::StudyError& e) {
    return study_refusal(e);
  }
}

}  // namespace leadtime::server
