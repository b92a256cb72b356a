#include "server/http/access.hpp"

#include <openssl/crypto.h>
#include <sys/stat.h>

#include <array>
#include <fstream>
#include <nlohmann/json.hpp>

#include "server/http/api_router.hpp"
#include "shared/core/error.hpp"
#include "shared/core/random_token.hpp"

namespace leadtime::server {

namespace http = boost::beast::http;
using nlohmann::json;

namespace {

constexpr std::size_t min_token_size = 32;

}  // namespace

std::string load_or_create_token(const std::filesystem::path& file, bool& created) {
  const std::string where = "experimenter token file '" + file.string() + "': ";
  created = false;
  std::error_code ec;
  if (!std::filesystem::exists(file, ec)) {
    if (file.has_parent_path()) std::filesystem::create_directories(file.parent_path(), ec);
    const std::string token = make_token();
    const mode_t old = ::umask(077);
    std::ofstream out(file);
    ::umask(old);
    out << token << "\n";
    out.close();
    if (!out) throw Error(where + "cannot write a new token there");
    created = true;
    return token;
  }
  std::ifstream in(file);
  if (!in) throw Error(where + "cannot read it");
  std::string token;
  std::getline(in, token);
  std::string extra;
  while (std::getline(in, extra)) {
    if (extra.find_first_not_of(" \t\r") != std::string::npos) throw Error(where + "must hold one line, the token");
  }
  while (!token.empty() && (token.back() == '\r' || token.back() == ' ' || token.back() == '\t')) token.pop_back();
  if (token.size() < min_token_size) {
    throw Error(where + "the token must be at least " + std::to_string(min_token_size) + " characters (it has " +
                std::to_string(token.size()) + "); delete the file to have a new one made");
  }
  for (const char c : token) {
    if (!is_token_char(c)) throw Error(where + "the token may hold only letters, digits, '_' and '-'");
  }
  return token;
}

bool same_token(std::string_view a, std::string_view b) noexcept {
  if (a.size() != b.size() || a.empty()) return false;
  return CRYPTO_memcmp(a.data(), b.data(), a.size()) == 0;
}

std::optional<std::string_view> bearer_token(std::string_view authorization) noexcept {
  constexpr std::string_view scheme = "Bearer ";
  if (authorization.size() <= scheme.size()) return std::nullopt;
  for (std::size_t i = 0; i < scheme.size(); ++i) {
    const char c = authorization[i];
    const char lower = (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c;
    const char want = (scheme[i] >= 'A' && scheme[i] <= 'Z') ? static_cast<char>(scheme[i] - 'A' + 'a') : scheme[i];
    if (lower != want) return std::nullopt;
  }
  std::string_view token = authorization.substr(scheme.size());
  while (!token.empty() && token.front() == ' ') token.remove_prefix(1);
  while (!token.empty() && token.back() == ' ') token.remove_suffix(1);
  if (token.empty()) return std::nullopt;
  return token;
}

std::optional<std::string_view> query_value(std::string_view target, std::string_view name) noexcept {
  const auto q = target.find('?');
  if (q == std::string_view::npos) return std::nullopt;
  std::string_view rest = target.substr(q + 1);
  while (!rest.empty()) {
    const auto amp = rest.find('&');
    const std::string_view pair = rest.substr(0, amp);
    const auto eq = pair.find('=');
    if (pair.substr(0, eq) == name) return eq == std::string_view::npos ? std::string_view() : pair.substr(eq + 1);
    if (amp == std::string_view::npos) break;
    rest.remove_prefix(amp + 1);
  }
  return std::nullopt;
}

namespace {

enum class Need : std::uint8_t { nobody, experimenter, experimenter_or_joined };

bool is_read(http::verb method) { return method == http::verb::get || method == http::verb::head; }

// What a request needs: the study data are written, exported and a subject's
// identity read by the experimenter only; sessions are made and ended by the
// experimenter; a throw is asked for by the experimenter or the session's operator.
Need needed(http::verb method, std::string_view path, bool open_practice) {
  const bool study_data = path == "/api/studies" || path.starts_with("/api/studies/") ||
                          path.starts_with("/api/subjects/") || path.starts_with("/api/study-sessions/") ||
                          path.starts_with("/api/trials/");
  if (path == "/api/exports" || path.starts_with("/api/exports/")) return Need::experimenter;
  if (path.starts_with("/api/subjects/") && path.ends_with("/identity")) return Need::experimenter;
  if (study_data) return is_read(method) ? Need::nobody : Need::experimenter;
  if (path == "/api/sessions" || path.starts_with("/api/sessions/")) {
    if (is_read(method) || open_practice) return Need::nobody;
    if (path.ends_with("/throws")) return Need::experimenter_or_joined;
    return Need::experimenter;
  }
  return Need::nobody;
}

ApiResponse refused(http::status status, const std::string& message) {
  ApiResponse r{status, json{{"error", message}}, ""};
  return r;
}

// "/api/sessions/12/throws" → 12.
std::optional<std::int64_t> session_of(std::string_view path) {
  constexpr std::string_view prefix = "/api/sessions/";
  const std::string_view rest = path.substr(prefix.size());
  return parse_session_id(rest.substr(0, rest.find('/')));
}

}  // namespace

std::optional<ApiResponse> check_api_access(http::verb method, std::string_view path, std::string_view authorization,
                                            const AppContext& app) {
  const Need need = needed(method, path, app.config.open_practice);
  if (need == Need::nobody) return std::nullopt;
  const auto token = bearer_token(authorization);
  if (!token) {
    return refused(http::status::unauthorized,
                   std::string(http::to_string(method)) + " " + std::string(path) +
                       " needs the experimenter's token: send 'Authorization: Bearer TOKEN' (the token is in " +
                       app.config.experimenter_token_file.string() + " on the server)");
  }
  if (same_token(*token, app.experimenter_token)) return std::nullopt;
  if (need == Need::experimenter_or_joined) {
    if (const auto id = session_of(path)) {
      const auto session = app.sessions.find_active(*id);
      if (session && same_token(*token, session->info().join_token)) return std::nullopt;
    }
    return refused(http::status::forbidden, "the token is neither the experimenter's nor this session's join token");
  }
  return refused(http::status::forbidden, "the token is not the experimenter's");
}

}  // namespace leadtime::server
