#include "server/http/access.hpp"

#include <openssl/crypto.h>
#include <sys/stat.h>

#include <algorithm>
#include <array>
#include <fstream>
#include <utility>
#include <vector>

#include "server/http/access_tokens.hpp"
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
constexpr std::array<RuleText, 8> rule_texts{{
    {Who::unset, "unset", "nobody: the route has no rule"},
    {Who::anyone, "anyone", "anyone"},
    {Who::reader, "reader", "the experimenter's token or an observer token"},
    {Who::experimenter, "experimenter", "the experimenter's token"},
    {Who::experimenter_or_practice, "experimenter_or_practice",
     "the experimenter's token; anyone in an open practice room"},
    {Who::experimenter_or_operator, "experimenter_or_operator",
     "the experimenter's token or the session's join token; anyone in an open practice room"},
    {Who::watcher_or_operator, "watcher_or_operator",
     "the session's watch link watches; its join token (or an open practice room) operates"},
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

std::string_view to_string(Caller caller) noexcept {
  switch (caller) {
    case Caller::experimenter:
      return "experimenter";
    case Caller::observer:
      return "observer";
    case Caller::operator_:
      return "operator";
    case Caller::watcher:
      return "watcher";
    case Caller::nobody:
      break;
  }
  return "nobody";
}

std::string_view describe(Who who) noexcept {
  return text_of(who).words;
}

std::string without_server_paths(std::string text, const ServerConfig& config) {
  std::vector<std::pair<std::string, std::string_view>> paths;
  const auto add = [&](const std::filesystem::path& p, std::string_view name) {
    if (p.empty()) return;
    std::error_code ec;
    for (const std::filesystem::path& form : {p, std::filesystem::absolute(p, ec)}) {
      // A bare name ("var") is too likely a word of the message itself.
      const std::string s = form.string();
      if (s.find('/') != std::string::npos && s.size() > 1) paths.emplace_back(s, name);
    }
  };
  add(config.experimenter_token_file, "<experimenter token file>");
  add(config.key_file, "<link key file>");
  add(config.db_path, "<database>");
  add(exports_folder(config), "<exports folder>");
  add(config.web_root, "<console folder>");
  add(config.migrations_dir, "<migrations folder>");
  add(config.protocols_dir, "<protocols folder>");
  add(config.db_path.parent_path(), "<database folder>");
  // The longest first, so a file is named before the folder it is in.
  std::stable_sort(paths.begin(), paths.end(),
                   [](const auto& a, const auto& b) { return a.first.size() > b.first.size(); });
  for (const auto& [path, name] : paths) {
    for (std::size_t at = text.find(path); at != std::string::npos; at = text.find(path, at + name.size())) {
      text.replace(at, path.size(), name);
    }
  }
  return text;
}

namespace {

// "POST /api/studies": the request as a refusal names it.
std::string route_name_of(const RouteCall& call) {
  return std::string(http::to_string(call.method)) + " " + std::string(call.path);
}

// Counts the refusal (when the server keeps count) and makes it.
ApiResponse refuse(const AppContext& app, AccessRefusal why, http::status status, std::string message) {
  if (app.tokens != nullptr) app.tokens->count(why);
  return api_error(status, std::move(message));
}

// What `token` is to this server: the experimenter's, an observer token (and
// whether it still admits), or neither.
struct Identified {
  Caller caller = Caller::nobody;
  TokenVerdict verdict = TokenVerdict::unknown;
  std::int64_t observer_id = 0;
};
Identified identify(std::string_view token, const AppContext& app) {
  if (same_token(token, app.experimenter_token)) return {Caller::experimenter, TokenVerdict::valid};
  if (app.tokens == nullptr) return {};
  const auto check = app.tokens->check_observer(token);
  if (!check.row) return {};
  return {Caller::observer, check.verdict, check.row->id};
}

// A revoked or expired observer token: 401 saying which, and nothing more.
std::optional<ApiResponse> refuse_spent(const Identified& who, const AppContext& app) {
  if (who.verdict == TokenVerdict::revoked) {
    return refuse(app, AccessRefusal::revoked, http::status::unauthorized, "the observer token was revoked");
  }
  if (who.verdict == TokenVerdict::expired) {
    return refuse(app, AccessRefusal::expired, http::status::unauthorized, "the observer token has expired");
  }
  return std::nullopt;
}

// The WebSocket rules: the session must be active; a join token given must
// be its join token and operates it (unless the caller asks to watch,
// ?observe=1); a watch token must be its watch link and watches it; with
// neither only an open practice room admits.
std::optional<ApiResponse> admit_to_session(Who who, RouteCall& call, const AppContext& app) {
  call.session = app.sessions.find_active(call.id);
  if (!call.session) return api_error(http::status::not_found, "no active session '" + std::string(call.id_text) + "'");
  const std::string which = "session " + std::to_string(call.id);
  const auto token = call.query.value("token");
  const auto watch = call.query.value("watch");
  const bool observe = call.query.value("observe") == "1";
  if (token) {
    if (!same_token(*token, call.session->info().join_token)) {
      return refuse(app, AccessRefusal::wrong_token, http::status::forbidden,
                    "the token is not " + which + "'s join token");
    }
    call.caller = Caller::operator_;
    call.operates = !observe;
  } else if (watch) {
    const TokenVerdict verdict =
        app.tokens != nullptr ? app.tokens->check_watch(call.id, *watch) : TokenVerdict::unknown;
    if (verdict == TokenVerdict::revoked) {
      return refuse(app, AccessRefusal::revoked, http::status::unauthorized,
                    "this watch link of " + which + " was revoked");
    }
    if (verdict != TokenVerdict::valid) {
      return refuse(app, AccessRefusal::wrong_token, http::status::forbidden,
                    "the watch token is not " + which + "'s watch link");
    }
    call.caller = Caller::watcher;
    call.operates = false;
  } else if (app.config.open_practice) {
    call.operates = !observe;
  } else if (who == Who::watcher_or_operator) {
    return refuse(app, AccessRefusal::no_token, http::status::unauthorized,
                  "watching " + which +
                      " needs its watch link from the experimenter (?watch=WATCH_TOKEN); "
                      "operating it, its join token (?token=JOIN_TOKEN)");
  }
  if (who == Who::session_operator && !call.operates) {
    return refuse(app, AccessRefusal::no_token, http::status::unauthorized,
                  "a haptic bridge operates the session: join with ?token=JOIN_TOKEN (the leadtime-bridge flag "
                  "--join-token)");
  }
  return std::nullopt;
}

// Reading the study data: the experimenter's token or an observer token that
// is neither revoked nor expired; in the Authorization header, or for a
// WebSocket (which a browser cannot give headers) in ?token=.
std::optional<ApiResponse> admit_reader(RouteCall& call, const std::optional<std::string>& token, bool upgrade,
                                        const AppContext& app) {
  if (!token) {
    return refuse(app, AccessRefusal::no_token, http::status::unauthorized,
                  route_name_of(call) + " reads study data: it needs the experimenter's token or an observer token, " +
                      (upgrade ? "given as ?token=TOKEN" : "sent as 'Authorization: Bearer TOKEN'"));
  }
  const Identified who = identify(*token, app);
  if (auto spent = refuse_spent(who, app)) return spent;
  if (who.caller == Caller::nobody) {
    return refuse(app, AccessRefusal::wrong_token, http::status::forbidden,
                  "the token is neither the experimenter's nor an observer token");
  }
  call.caller = who.caller;
  call.observer_token_id = who.observer_id;
  return std::nullopt;
}

// The API's writing rules: the experimenter's token in the Authorization
// header, or for a throw the session's join token there.
std::optional<ApiResponse> admit_bearer(Who who, RouteCall& call, std::string_view authorization,
                                        const AppContext& app) {
  const auto token = bearer_token(authorization);
  if (!token) {
    return refuse(app, AccessRefusal::no_token, http::status::unauthorized,
                  route_name_of(call) +
                      " needs the experimenter's token: send 'Authorization: Bearer TOKEN' (the server keeps it "
                      "in its experimenter token file, docs/access.md)");
  }
  const Identified id = identify(*token, app);
  if (id.caller == Caller::experimenter) {
    call.caller = Caller::experimenter;
    return std::nullopt;
  }
  if (who == Who::experimenter_or_operator) {
    const auto session = app.sessions.find_active(call.id);
    if (session && same_token(*token, session->info().join_token)) {
      call.caller = Caller::operator_;
      return std::nullopt;
    }
  }
  if (auto spent = refuse_spent(id, app)) return spent;
  if (id.caller == Caller::observer) {
    return refuse(app, AccessRefusal::read_only, http::status::forbidden,
                  "an observer token only reads: " + route_name_of(call) + " needs the experimenter's token");
  }
  if (who == Who::experimenter_or_operator) {
    return refuse(app, AccessRefusal::wrong_token, http::status::forbidden,
                  "the token is neither the experimenter's nor this session's join token");
  }
  return refuse(app, AccessRefusal::wrong_token, http::status::forbidden, "the token is not the experimenter's");
}

}  // namespace

std::optional<ApiResponse> admit(Who who, RouteCall& call, std::string_view authorization, bool upgrade,
                                 const AppContext& app) {
  switch (who) {
    case Who::anyone:
      return std::nullopt;
    case Who::reader: {
      std::optional<std::string> token = call.query.value("token");
      if (!upgrade) {
        const auto bearer = bearer_token(authorization);
        token = bearer ? std::optional<std::string>(*bearer) : std::nullopt;
      }
      return admit_reader(call, token, upgrade, app);
    }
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
