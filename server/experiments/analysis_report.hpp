#pragma once

// The intent analyses of a study (intent_analysis.hpp) from its recording,
// for GET /api/studies/{id}/analyses and the export: the catching trials
// loaded from the database, and the results as JSON (docs/analyses.md) and
// as tidy tables (analysis_*.csv in the export, described in
// docs/data_dictionary.csv). Computed on request, nothing cached: 300
// synthetic trials take about 0.8 s with targets at a console's 60 Hz and
// about 3 s at a haptic device's 1 kHz (the predictor's replays and Fig.
// 4.16's pairs dominate; docs/analyses.md).

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "server/experiments/intent_analysis.hpp"
#include "server/storage/database.hpp"

namespace leadtime::server::experiments {

struct AnalysisFilter {
  std::optional<std::string> subject_code;
  std::optional<std::string> system;
  bool recorded_only = true;  // practice trials left out, as the thesis's analyses do
};

// The study's catching trials that ran to a throw outcome (completed, or
// redone after it), in the order run. Hand times are seconds from each
// trial's start at the time the target acts (received + the session's τv);
// ball times seconds from the trial's start as received.
[[nodiscard]] std::vector<RecordedTrial> load_trials(storage::Database& db, std::int64_t study_id,
                                                     const AnalysisFilter& filter);

[[nodiscard]] nlohmann::json analysis_json(const StudyAnalysis& analysis, const AnalysisParams& params);

// One tidy table of the results: a column per name, a row per entry.
using Cell = std::variant<std::monostate, std::int64_t, double, std::string>;
struct AnalysisTable {
  std::string name;  // the file without extension, e.g. analysis_trials
  std::vector<std::string> columns;
  std::vector<std::vector<Cell>> rows;
};
[[nodiscard]] std::vector<AnalysisTable> analysis_tables(const StudyAnalysis& analysis);

}  // namespace leadtime::server::experiments
