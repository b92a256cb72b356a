#include "server/http/access.hpp"

#include <openssl/crypto.h>
#include <sys/stat.h>

#include <array>
#include <fstream>

#include "server/http/app_context.hpp"
#include "server/http/route_table.hpp"
#include "shared/core/error.hpp"
#include "shared/core/random_token.hpp"

namespace leadtime::server {

namespace http = boost::beast::http;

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

namespace {

// Each rule's name (--print-routes) and the rule in words.
struct RuleText {
  Who who;
  std::string_view name;
  std::string_view words;
};
constexpr std::array<RuleText, 7> rule_texts{{
    {Who::unset, "unset", "nobody: the route has no rule"},
    {Who::anyone, "anyone", "anyone"},
    {Who::experimenter, "experimenter", "the experimenter's token"},
    {Who::experimenter_or_practice, "experimenter_or_practice",
     "the experimenter's token; anyone in an open practice room"},
    {Who::experimenter_or_operator, "experimenter_or_operator",
     "the experimenter's token or the session's join token; anyone in an open practice room"},
    {Who::watcher_or_operator, "watcher_or_operator",
     "anyone watches; the session's join token (or an open practice room) operates"},
    {Who::session_operator, "session_operator", "the session's join token; anyone in an open practice room"},
}};

const RuleText& text_of(Who who) noexcept {
  for (const RuleText& t : rule_texts) {
    if (t.who == who) return t;
  }
  return rule_texts[0];
}

}  // namespace

std::string_view to_string(Who who) noexcept {
  return text_of(who).name;
}

std::string_view describe(Who who) noexcept {
  return text_of(who).words;
}

namespace {

// "POST /api/studies": the request as a refusal names it.
std::string route_name_of(const RouteCall& call) {
  return std::string(http::to_string(call.method)) + " " + std::string(call.path);
}

// The WebSocket rules: the session must be active; a token given must be its
// join token; the caller operates unless it asks to watch (?observe=1).
std::optional<ApiResponse> admit_to_session(Who who, RouteCall& call, const AppContext& app) {
  call.session = app.sessions.find_active(call.id);
  if (!call.session) return api_error(http::status::not_found, "no active session '" + std::string(call.id_text) + "'");
  const auto token = call.query.value("token");
  if (token && !same_token(*token, call.session->info().join_token)) {
    return api_error(http::status::forbidden, "the token is not session " + std::to_string(call.id) + "'s join token");
  }
  const bool observe = call.query.value("observe") == "1";
  call.operates = !observe && (token.has_value() || app.config.open_practice);
  if (who == Who::session_operator && !call.operates) {
    return api_error(http::status::unauthorized,
                     "a haptic bridge operates the session: join with ?token=JOIN_TOKEN (the leadtime-bridge flag "
                     "--join-token)");
  }
  return std::nullopt;
}

// The API rules: the experimenter's token in the Authorization header, or
// for a throw the session's join token there.
std::optional<ApiResponse> admit_bearer(Who who, const RouteCall& call, std::string_view authorization,
                                        const AppContext& app) {
  const auto token = bearer_token(authorization);
  if (!token) {
    return api_error(http::status::unauthorized,
                     route_name_of(call) +
                         " needs the experimenter's token: send 'Authorization: Bearer TOKEN' (the "
                         "token is in " +
                         app.config.experimenter_token_file.string() + " on the server)");
  }
  if (same_token(*token, app.experimenter_token)) return std::nullopt;
  if (who == Who::experimenter_or_operator) {
    const auto session = app.sessions.find_active(call.id);
    if (session && same_token(*token, session->info().join_token)) return std::nullopt;
    return api_error(http::status::forbidden, "the token is neither the experimenter's nor this session's join token");
  }
  return api_error(http::status::forbidden, "the token is not the experimenter's");
}

}  // namespace

std::optional<ApiResponse> admit(Who who, RouteCall& call, std::string_view authorization, bool upgrade,
                                 const AppContext& app) {
  switch (who) {
    case Who::anyone:
      return std::nullopt;
    case Who::watcher_or_operator:
    case Who::session_operator:
      if (upgrade) return admit_to_session(who, call, app);
      break;  // a session's join token comes in a WebSocket's query only
    case Who::experimenter_or_practice:
    case Who::experimenter_or_operator:
      if (app.config.open_practice) return std::nullopt;
      [[fallthrough]];
    case Who::experimenter:
      return admit_bearer(who, call, authorization, app);
    case Who::unset:
      break;
  }
  return api_error(http::status::forbidden, route_name_of(call) + " admits nobody");
}

}  // namespace leadtime::server
