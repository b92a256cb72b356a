#pragma once

// A wall-clock time as ISO 8601 UTC to the second ("2026-12-24T15:04:05Z"),
// as the API and the export manifests write it.

#include <chrono>
#include <string>

namespace leadtime {

[[nodiscard]] std::string utc_text(std::chrono::system_clock::time_point at);

}  // namespace leadtime
