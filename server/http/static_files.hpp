#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

namespace leadtime::server {

// Maps a URL path to a file under the console's web root: "/" is index.html;
// anything that tries to leave the root ("..", NUL, backslash) maps to nothing.
[[nodiscard]] std::optional<std::filesystem::path> resolve_static_path(const std::filesystem::path& root,
                                                                       std::string_view url_path);

[[nodiscard]] std::string_view mime_type(const std::filesystem::path& file) noexcept;

}  // namespace leadtime::server
