#include "server/http/socket_routes.hpp"

#include "server/experiments/schedule_repository.hpp"
#include "server/http/app_parts.hpp"
#include "server/http/handoff.hpp"
#include "server/http/haptics_socket.hpp"
#include "server/http/replay_socket.hpp"
#include "server/http/websocket_session.hpp"
#include "shared/core/error.hpp"
#include "shared/models/arm_controller.hpp"

namespace leadtime::server {

namespace http = boost::beast::http;
using nlohmann::json;

namespace {

// Loads the recorded stretch and hands the connection to a replay of it.
std::optional<ApiResponse> play(storage::Database& db, const experiments::ReplayRange& range, json about,
                                AppContext& app, Handoff& connection) {
  models::FunnelParams funnel;
  if (app.world != nullptr && app.world->map().arm) {
    // As live: the funnel stops half a metre behind the arm's base.
    funnel.stop_x_m += models::place_arm(*app.world->map().arm).room_T_base.translation().x();
  }
  std::optional<experiments::Replay> replay;
  try {
    replay = experiments::Replay::load(db, range, funnel, models::ArmControllerParams{}.ball);
  } catch (const Error& e) {
    return api_error(http::status::conflict, e.what());
  }
  std::make_shared<ReplaySocket>(connection.take_socket(), std::move(*replay),
                                 app.world != nullptr ? app.world->scene_frame() : nullptr, std::move(about))
      ->run(connection.take_request());
  return std::nullopt;
}

}  // namespace

std::optional<ApiResponse> join_console(const RouteCall& call, AppContext& app, Handoff& connection) {
  std::make_shared<WebSocketSession>(connection.take_socket(), call.session, call.operates,
                                     app.config.consoles.slow_observer_timeout)
      ->run(connection.take_request());
  return std::nullopt;
}

std::optional<ApiResponse> join_bridge(const RouteCall& call, AppContext&, Handoff& connection) {
  std::make_shared<HapticsSocket>(connection.take_socket(), call.session)->run(connection.take_request());
  return std::nullopt;
}

std::optional<ApiResponse> replay_trial(const RouteCall& call, AppContext& app, Handoff& connection) {
  storage::Database& db = database(app);
  if (app.schedule == nullptr) return api_error(http::status::service_unavailable, "no studies on this server");
  const std::int64_t id = call.id;
  const experiments::Trial tr = app.schedule->trial(id);  // a StudyError (404) for none
  if (!tr.started_at || !tr.ended_at || !tr.session_id) {
    return api_error(http::status::conflict, "trial " + std::to_string(id) + " is " +
                                                 std::string(experiments::name_of(tr.state)) +
                                                 ": only a trial that has run and ended can be replayed");
  }
  // Half a second either side: the arm at home before "go", the ball's end after the outcome.
  constexpr std::int64_t margin_ns = 500'000'000;
  const experiments::ReplayRange range{*tr.session_id, tr.started_at->count() - margin_ns,
                                       tr.ended_at->count() + margin_ns};
  json about = {{"trial_id", id},
                {"system", tr.system},
                {"number", tr.number},
                {"trial_from_s", margin_ns * 1e-9},
                {"trial_to_s", static_cast<double>(range.to_ns - range.from_ns - margin_ns) * 1e-9}};
  return play(db, range, std::move(about), app, connection);
}

std::optional<ApiResponse> replay_session(const RouteCall& call, AppContext& app, Handoff& connection) {
  storage::Database& db = database(app);
  const std::int64_t id = call.id;
  if (!app.sessions.session_json(id)) return api_error(http::status::not_found, "no session " + std::to_string(id));
  storage::Statement span(
      db,
      "SELECT min(lo), max(hi) FROM ("
      "SELECT min(received_at_ns) AS lo, max(received_at_ns) AS hi FROM odometry WHERE session_id = ?1 "
      "UNION ALL SELECT min(received_at_ns), max(received_at_ns) FROM arm_states WHERE session_id = ?1)");
  span.bind(1, id);
  if (!span.step() || span.column_is_null(0)) {
    return api_error(http::status::conflict, "session " + std::to_string(id) + " has nothing recorded to replay");
  }
  return play(db, {id, span.column_int(0), span.column_int(1)}, json{{"session_id", id}}, app, connection);
}

}  // namespace leadtime::server
