#pragma once

// The effective configuration as canonical JSON (keys sorted, no spaces,
// every value the server runs with, defaults included) and its SHA-256, so
// a session's provenance says exactly how the server was set up: two
// sessions with the same hash ran with the same settings.

#include <nlohmann/json.hpp>
#include <string>

#include "server/config/server_config.hpp"

namespace leadtime::server {

// Every field of `config`, named as in the config file where it has a key
// there; times in the unit of their name, emulated links in their flag form.
[[nodiscard]] nlohmann::json effective_config_json(const ServerConfig& config);

// Lower-case hex SHA-256 of effective_config_json(config).dump().
[[nodiscard]] std::string config_sha256(const ServerConfig& config);

// Hex SHA-256 of `text`.
[[nodiscard]] std::string sha256_hex(const std::string& text);

}  // namespace leadtime::server
