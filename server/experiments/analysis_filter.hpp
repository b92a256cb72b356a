#pragma once

// Which of a study's catching trials its intent analyses cover
// (GET /api/studies/{id}/analyses?subject=&system=&interface=&recorded=).

#include <cstdint>
#include <optional>
#include <string>

namespace leadtime::server::experiments {

struct AnalysisFilter {
  std::optional<std::string> subject_code;
  std::optional<std::string> system;
  std::optional<std::string> interface;  // display or xr: the thesis's Table 4.1 (a) and (b), Figs. 4.17–4.18 per interface
  bool recorded_only = true;  // practice trials left out, as the thesis's analyses do
};

// The analyses one request asks for, once its study and filter are checked.
struct AnalysisRequest {
  std::int64_t study_id = 0;
  AnalysisFilter filter;
};

}  // namespace leadtime::server::experiments
