#include "server/http/access_routes.hpp"

#include <algorithm>
#include <string>

#include "server/config/json_fields.hpp"
#include "server/http/access_tokens.hpp"
#include "server/http/app_parts.hpp"
#include "shared/core/error.hpp"

namespace leadtime::server {

namespace http = boost::beast::http;
using nlohmann::json;

namespace {

// The experimenter pages take a token from their link and keep it for the tab.
std::string observer_url(const std::string& token) {
  return "/experimenter.html?token=" + token;
}

json watch_json(std::int64_t session_id, const std::string& token) {
  return json{{"session_id", session_id},
              {"watch_token", token},
              {"watch_url", "/?session=" + std::to_string(session_id) + "&watch=" + token}};
}

// The session, which must be active: a watch or join link admits to a live session only.
std::shared_ptr<Session> require_active(const RouteCall& call, AppContext& app, std::string_view who = "watch") {
  if (auto session = app.sessions.find_active(call.id)) return session;
  if (!app.sessions.session_json(call.id)) {
    throw Refusal(http::status::not_found, "no session " + std::to_string(call.id));
  }
  throw Refusal(http::status::conflict, "session " + std::to_string(call.id) + " has ended: nobody can " +
                                            std::string(who) + " it (replay it instead)");
}

json join_link_json(const Session& session) {
  const SessionInfo& info = session.info();
  return json{
      {"session_id", info.id}, {"join_token", info.join_token}, {"join_url", join_url(info.id, info.join_token)}};
}

}  // namespace

std::string join_url(std::int64_t session_id, const std::string& join_token) {
  return "/?session=" + std::to_string(session_id) + "&token=" + join_token;
}

ApiResponse get_join_link(const RouteCall& call, AppContext& app) {
  return reply(http::status::ok, join_link_json(*require_active(call, app, "operate")));
}

ApiResponse reissue_join_link(const RouteCall& call, AppContext& app) {
  const auto session = require_active(call, app, "operate");
  (void)session->reissue_join_token();
  return reply(http::status::created, join_link_json(*session));
}

ApiResponse get_access(const RouteCall& call, AppContext& app) {
  if (call.caller != Caller::observer) return reply(http::status::ok, json{{"role", "experimenter"}});
  const auto tokens = access_tokens(app).observers();
  const auto it = std::find_if(tokens.begin(), tokens.end(),
                               [&](const ObserverToken& t) { return t.id == call.observer_token_id; });
  json body{{"role", "observer"}};
  if (it != tokens.end()) {
    body["label"] = it->label;
    body["expires_at"] = it->expires_at ? json(*it->expires_at) : json(nullptr);
  }
  return reply(http::status::ok, std::move(body));
}

ApiResponse list_observer_tokens(const RouteCall&, AppContext& app) {
  AccessTokens& tokens = access_tokens(app);
  json list = json::array();
  for (const ObserverToken& t : tokens.observers()) list.push_back(observer_token_json(t));
  return reply(http::status::ok, json{{"observer_tokens", std::move(list)}, {"refusals", tokens.refusals_json()}});
}

ApiResponse create_observer_token(const RouteCall& call, AppContext& app) {
  AccessTokens& tokens = access_tokens(app);
  const json body = call.json();
  std::string label;
  std::optional<std::chrono::seconds> lifetime;
  try {
    JsonFields f(body, "");
    label = f.required_text("label", AccessTokens::max_label);
    if (const auto s = f.integer("expires_in_s", 1, AccessTokens::max_lifetime.count())) {
      lifetime = std::chrono::seconds(*s);
    }
    f.finish();
  } catch (const Error& e) {
    throw bad_request(e.what());
  }
  const AccessTokens::Made made = tokens.make_observer(label, lifetime);
  json answer = observer_token_json(made.row);
  answer["token"] = made.token;
  answer["url"] = observer_url(made.token);
  return reply(http::status::created, std::move(answer));
}

ApiResponse revoke_observer_token(const RouteCall& call, AppContext& app) {
  const auto revoked = access_tokens(app).revoke_observer(call.id);
  if (!revoked) return api_error(http::status::not_found, "no observer token " + std::to_string(call.id));
  return reply(http::status::ok, observer_token_json(*revoked));
}

ApiResponse get_watch_link(const RouteCall& call, AppContext& app) {
  require_active(call, app);
  const auto token = access_tokens(app).watch_token(call.id);
  // None yet (or revoked): said as nulls, for a page that then makes one.
  if (!token)
    return reply(http::status::ok, json{{"session_id", call.id}, {"watch_token", nullptr}, {"watch_url", nullptr}});
  return reply(http::status::ok, watch_json(call.id, *token));
}

ApiResponse create_watch_link(const RouteCall& call, AppContext& app) {
  require_active(call, app);
  return reply(http::status::created, watch_json(call.id, access_tokens(app).make_watch(call.id)));
}

ApiResponse revoke_watch_link(const RouteCall& call, AppContext& app) {
  if (!app.sessions.session_json(call.id)) {
    return api_error(http::status::not_found, "no session " + std::to_string(call.id));
  }
  if (!access_tokens(app).revoke_watch(call.id)) {
    return api_error(http::status::not_found, "session " + std::to_string(call.id) + " has no watch link");
  }
  return reply(http::status::ok, json{{"session_id", call.id}, {"watch_token", nullptr}, {"watch_url", nullptr}});
}

}  // namespace leadtime::server
