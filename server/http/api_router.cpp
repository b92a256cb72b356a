#include "server/http/api_router.hpp"

#include "server/experiments/study_error.hpp"
#include "server/http/route_table.hpp"
#include "server/http/routes.hpp"
#include "shared/core/error.hpp"

namespace leadtime::server {

namespace http = boost::beast::http;

namespace {

// Finds the route, applies its rule, calls `answer` with the route and the
// call; the refusals a handler throws become their answers.
template <class Answer>
auto route(http::verb method, std::string_view path, std::string_view query, std::string_view body,
           std::string_view authorization, bool upgrade, AppContext& app, Answer answer)
    -> decltype(answer(std::declval<const Route&>(), std::declval<RouteCall&>())) {
  try {
    auto found = server_routes().find(method, path, upgrade);
    if (auto* refused = std::get_if<ApiResponse>(&found)) return std::move(*refused);
    const auto& match = std::get<RouteTable::Match>(found);
    const Query parsed(query);
    RouteCall call{method, path, match.id, match.id_text, parsed, body};
    if (auto refused = admit(match.route->who, call, authorization, upgrade, app)) return std::move(*refused);
    return answer(*match.route, call);
  } catch (const Refusal& e) {
    return api_error(e.status(), e.what());
  } catch (const experiments::StudyError& e) {
    return study_refusal(e);
  } catch (const Error& e) {
    return api_error(http::status::internal_server_error, e.what());
  }
}

}  // namespace

namespace {

// A refusal tells the caller what is wrong, never where the server keeps its files.
ApiResponse public_answer(ApiResponse r, const AppContext& app) {
  if (auto error = r.body.find("error"); error != r.body.end() && error->is_string()) {
    *error = without_server_paths(error->get<std::string>(), app.config);
  }
  return r;
}

}  // namespace

ApiResponse answer_api(http::verb method, std::string_view path, std::string_view query, std::string_view body,
                       std::string_view authorization, AppContext& app) {
  return public_answer(
      route(method, path, query, body, authorization, false, app,
            [&](const Route& r, const RouteCall& call) { return std::get<ApiHandler>(r.handler)(call, app); }),
      app);
}

std::optional<ApiResponse> answer_upgrade(std::string_view path, std::string_view query, AppContext& app,
                                          Handoff& connection) {
  auto refused = route(http::verb::get, path, query, {}, {}, true, app,
                       [&](const Route& r, const RouteCall& call) -> std::optional<ApiResponse> {
                         return std::get<UpgradeHandler>(r.handler)(call, app, connection);
                       });
  if (refused) return public_answer(*std::move(refused), app);
  return refused;
}

}  // namespace leadtime::server
