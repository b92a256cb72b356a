#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace leadtime::server {

// Serializes JSON for a client. Messages may quote what a client sent (a URL,
// the bytes a parser stopped at), which need not be UTF-8: invalid bytes become
// U+FFFD instead of throwing.
[[nodiscard]] inline std::string json_text(const nlohmann::json& j) {
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace leadtime::server
