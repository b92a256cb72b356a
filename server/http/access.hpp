#pragma once

// Who may do what (docs/access.md):
// - the experimenter's token (Authorization: Bearer …) for every write to the
//   study data, every export and a subject's identity, and to create or end
//   teleoperation sessions;
// - a session's join token (given when the session is made) to operate it:
//   a console or haptic bridge joins /ws/sessions/{id}?token=…; a console
//   without one watches read-only;
// - everyone else (observers) reads.
// `open_practice` lets anyone create and operate sessions (a demo or a
// practice room, never a study).

#include <boost/beast/http/verb.hpp>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

namespace leadtime::server {

struct AppContext;
struct ApiResponse;

// Reads the experimenter token from `file`, or makes one there (mode 0600)
// when there is no such file. Throws leadtime::Error naming the file when it
// cannot, or when the file holds no usable token (at least 32 characters of
// [A-Za-z0-9_-], one line).
[[nodiscard]] std::string load_or_create_token(const std::filesystem::path& file, bool& created);

// Constant-time equality of two tokens.
[[nodiscard]] bool same_token(std::string_view a, std::string_view b) noexcept;

// The token of an "Authorization: Bearer TOKEN" header; nothing otherwise.
[[nodiscard]] std::optional<std::string_view> bearer_token(std::string_view authorization) noexcept;

// The value of `name` in a request target's query ("/x?a=1&token=T"), undecoded.
[[nodiscard]] std::optional<std::string_view> query_value(std::string_view target, std::string_view name) noexcept;

// Nothing when the request may go on; otherwise the 401 or 403 to send.
[[nodiscard]] std::optional<ApiResponse> check_api_access(boost::beast::http::verb method, std::string_view path,
                                                          std::string_view authorization, const AppContext& app);

}  // namespace leadtime::server
