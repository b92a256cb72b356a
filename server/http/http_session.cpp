#include "server/http/http_session.hpp"

#include <boost/asio/dispatch.hpp>
#include <boost/beast/websocket/rfc6455.hpp>
#include <cstdio>

#include "server/http/access.hpp"
#include "server/http/api_router.hpp"
#include "server/http/json_text.hpp"
#include "server/http/socket_failure.hpp"
#include "server/http/static_files.hpp"
#include "server/experiments/analysis_worker.hpp"
#include "server/experiments/schedule_repository.hpp"
#include "server/http/haptics_socket.hpp"
#include "server/http/replay_socket.hpp"
#include "shared/core/error.hpp"
#include "shared/models/arm_controller.hpp"
#include "server/http/websocket_session.hpp"
#include "shared/core/version.hpp"

namespace leadtime::server {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using nlohmann::json;

namespace {

void fail(const boost::system::error_code& ec, const char* what) { report_socket_failure("http", ec, what); }

// The path of a request target, without its query.
std::string_view path_of(beast::string_view target_view) {
  const std::string_view target(target_view.data(), target_view.size());
  const auto q = target.find('?');
  return q == std::string_view::npos ? target : target.substr(0, q);
}

std::string error_body(const std::string& message) { return json_text(json{{"error", message}}); }

}  // namespace

HttpSession::HttpSession(asio::ip::tcp::socket&& socket, AppContext& app) : stream_(std::move(socket)), app_(app) {}

void HttpSession::run() {
  asio::dispatch(stream_.get_executor(), [self = shared_from_this()] { self->do_read(); });
}

void HttpSession::do_read() {
  parser_.emplace();
  parser_->body_limit(body_limit);
  stream_.expires_after(std::chrono::seconds(30));
  http::async_read(stream_, buffer_, *parser_,
                   [self = shared_from_this()](const boost::system::error_code& ec, std::size_t n) {
                     self->on_read(ec, n);
                   });
}

void HttpSession::on_read(const boost::system::error_code& ec, std::size_t) {
  if (ec == http::error::end_of_stream) return do_close();
  if (ec == http::error::body_limit) {
    return send_json(http::status::payload_too_large,
                     error_body("request body over " + std::to_string(body_limit) + " bytes"));
  }
  if (ec) {
    if (ec.category() == http::make_error_code(http::error::bad_target).category()) {
      // A request Beast could not parse: say so, then close.
      return send_json(http::status::bad_request, error_body("malformed HTTP request: " + ec.message()));
    }
    return fail(ec, "read");
  }
  try {
    if (websocket::is_upgrade(parser_->get())) return upgrade_to_websocket();
    handle_request();
  } catch (const std::exception& e) {
    // A bug must cost one request, not the server.
    std::fprintf(stderr, "leadtime-server: http: internal error: %s\n", e.what());
    send_json(http::status::internal_server_error, error_body(std::string("internal error: ") + e.what()));
  }
}

namespace {

// The stretch /ws/replay/trials/{id} or /ws/replay/sessions/{id} names, or
// why there is none (status and message).
struct ReplayTarget {
  experiments::ReplayRange range;
  json about;
  http::status refusal = http::status::ok;
  std::string message;
};

ReplayTarget replay_target(std::string_view rest, AppContext& app) {
  ReplayTarget t;
  const auto refuse = [&](http::status s, std::string m) {
    t.refusal = s;
    t.message = std::move(m);
    return t;
  };
  const bool trial = rest.starts_with("trials/");
  if (!trial && !rest.starts_with("sessions/")) return refuse(http::status::not_found, "no replay route");
  const auto id = parse_session_id(rest.substr(rest.find('/') + 1));
  if (!id) return refuse(http::status::not_found, "no replay of '" + std::string(rest) + "': ids are positive whole numbers");
  if (app.db == nullptr) return refuse(http::status::service_unavailable, "no database on this server");
  if (trial) {
    if (app.schedule == nullptr) return refuse(http::status::service_unavailable, "no studies on this server");
    try {
      const experiments::Trial tr = app.schedule->trial(*id);
      if (!tr.started_at || !tr.ended_at || !tr.session_id) {
        return refuse(http::status::conflict, "trial " + std::to_string(*id) + " is " +
                                                  std::string(experiments::name_of(tr.state)) +
                                                  ": only a trial that has run and ended can be replayed");
      }
      // Half a second either side: the arm at home before "go", the ball's end after the outcome.
      constexpr std::int64_t margin_ns = 500'000'000;
      t.range = {*tr.session_id, tr.started_at->count() - margin_ns, tr.ended_at->count() + margin_ns};
      t.about = {{"trial_id", *id}, {"system", tr.system}, {"number", tr.number}, {"trial_from_s", margin_ns * 1e-9},
                 {"trial_to_s", static_cast<double>(t.range.to_ns - t.range.from_ns - margin_ns) * 1e-9}};
      return t;
    } catch (const experiments::StudyError& e) {
      return refuse(http::status::not_found, e.what());
    }
  }
  if (!app.sessions.session_json(*id)) return refuse(http::status::not_found, "no session " + std::to_string(*id));
  // A whole session: from its first recorded sample to its last.
  storage::Statement span(*app.db,
                          "SELECT min(lo), max(hi) FROM ("
                          "SELECT min(received_at_ns) AS lo, max(received_at_ns) AS hi FROM odometry WHERE session_id = ?1 "
                          "UNION ALL SELECT min(received_at_ns), max(received_at_ns) FROM arm_states WHERE session_id = ?1)");
  span.bind(1, *id);
  if (!span.step() || span.column_is_null(0)) {
    return refuse(http::status::conflict, "session " + std::to_string(*id) + " has nothing recorded to replay");
  }
  t.range = {*id, span.column_int(0), span.column_int(1)};
  t.about = {{"session_id", *id}};
  return t;
}

}  // namespace

void HttpSession::upgrade_to_replay(std::string_view rest) {
  ReplayTarget t = replay_target(rest, app_);
  if (t.refusal != http::status::ok) return send_json(t.refusal, error_body(t.message));
  models::FunnelParams funnel;
  if (app_.world != nullptr && app_.world->map().arm) {
    // As live: the funnel stops half a metre behind the arm's base.
    funnel.stop_x_m += models::place_arm(*app_.world->map().arm).room_T_base.translation().x();
  }
  std::optional<experiments::Replay> replay;
  try {
    replay = experiments::Replay::load(*app_.db, t.range, funnel, models::ArmControllerParams{}.ball);
  } catch (const Error& e) {
    return send_json(http::status::conflict, error_body(e.what()));
  }
  stream_.expires_never();
  std::make_shared<ReplaySocket>(stream_.release_socket(), std::move(*replay),
                                 app_.world != nullptr ? app_.world->scene_frame() : nullptr, std::move(t.about))
      ->run(parser_->release());
}

void HttpSession::upgrade_to_websocket() {
  const auto& req = parser_->get();
  const std::string_view path = path_of(req.target());
  constexpr std::string_view replay_prefix = "/ws/replay/";
  if (path.starts_with(replay_prefix)) return upgrade_to_replay(path.substr(replay_prefix.size()));
  constexpr std::string_view prefix = "/ws/sessions/";
  if (!path.starts_with(prefix)) {
    return send_json(http::status::not_found, error_body("no WebSocket route " + std::string(path)));
  }
  // /ws/sessions/{id} is a console's; /ws/sessions/{id}/haptics a haptic bridge's.
  std::string_view rest = path.substr(prefix.size());
  constexpr std::string_view haptics_suffix = "/haptics";
  const bool haptics = rest.ends_with(haptics_suffix);
  if (haptics) rest.remove_suffix(haptics_suffix.size());
  const auto id = parse_session_id(rest);
  auto session = id ? app_.sessions.find_active(*id) : nullptr;
  if (!session) {
    return send_json(http::status::not_found, error_body("no active session '" + std::string(rest) + "'"));
  }
  // The join token operates the session; a console without one watches.
  const std::string_view target(req.target().data(), req.target().size());
  const auto token = query_value(target, "token");
  if (token && !same_token(*token, session->info().join_token)) {
    return send_json(http::status::forbidden, error_body("the token is not session " + std::to_string(*id) +
                                                         "'s join token"));
  }
  const bool observe = query_value(target, "observe") == std::string_view("1");
  const bool operates = !observe && (token.has_value() || app_.config.open_practice);
  if (haptics && !operates) {
    return send_json(http::status::unauthorized,
                     error_body("a haptic bridge operates the session: join with ?token=JOIN_TOKEN (the leadtime-bridge "
                                "flag --join-token)"));
  }
  // Once upgraded the connection no longer belongs to this HTTP session.
  stream_.expires_never();
  if (haptics) {
    std::make_shared<HapticsSocket>(stream_.release_socket(), std::move(session))->run(parser_->release());
  } else {
    std::make_shared<WebSocketSession>(stream_.release_socket(), std::move(session), operates)
        ->run(parser_->release());
  }
}

void HttpSession::handle_request() {
  const auto& req = parser_->get();
  const std::string_view path = path_of(req.target());
  if (path.starts_with("/api/") || path == "/api") {
    const auto authorization = req[http::field::authorization];
    if (auto refused = check_api_access(req.method(), path, {authorization.data(), authorization.size()}, app_)) {
      return send_json(refused->status, json_text(refused->body), "",
                       refused->status == http::status::unauthorized);
    }
    const std::string_view target(req.target().data(), req.target().size());
    const auto q = target.find('?');
    const ApiResponse r = handle_api(req.method(), path, req.body(), app_,
                                     q == std::string_view::npos ? std::string_view() : target.substr(q + 1));
    if (r.file) return send_download(*r.file);
    if (r.analyses) return answer_analyses(std::move(*r.analyses));
    return send_json(r.status, json_text(r.body), r.allow);
  }
  if (req.method() != http::verb::get && req.method() != http::verb::head) {
    return send_json(http::status::method_not_allowed,
                     error_body(std::string(req.method_string()) + " is not allowed on " + std::string(path)),
                     "GET, HEAD");
  }
  serve_static();
}

void HttpSession::serve_static() {
  const auto& req = parser_->get();
  const std::string_view path = path_of(req.target());
  const auto file = resolve_static_path(app_.config.web_root, path);
  if (!file) return send_json(http::status::bad_request, error_body("bad path " + std::string(path)));
  beast::error_code ec;
  http::file_body::value_type body;
  std::error_code fs_ec;
  if (std::filesystem::is_regular_file(*file, fs_ec)) {
    body.open(file->c_str(), beast::file_mode::scan, ec);
  } else {
    ec = beast::errc::make_error_code(beast::errc::no_such_file_or_directory);
  }
  if (ec) {
    if (path == "/" && !std::filesystem::exists(app_.config.web_root, fs_ec)) {
      return send_json(http::status::service_unavailable,
                       error_body("the console is not built: no folder " + app_.config.web_root.string() +
                                  " (run scripts/setup.sh, or pass --web-root)"));
    }
    return send_json(http::status::not_found, error_body("no route for GET " + std::string(path)));
  }
  const auto size = body.size();
  if (req.method() == http::verb::head) {
    http::response<http::empty_body> res{http::status::ok, req.version()};
    res.set(http::field::server, std::string("leadtime/") + version_string);
    res.set(http::field::content_type, std::string(mime_type(*file)));
    res.content_length(size);
    res.keep_alive(req.keep_alive());
    return send(std::move(res));
  }
  http::response<http::file_body> res{std::piecewise_construct, std::make_tuple(std::move(body)),
                                      std::make_tuple(http::status::ok, req.version())};
  res.set(http::field::server, std::string("leadtime/") + version_string);
  res.set(http::field::content_type, std::string(mime_type(*file)));
  // Vite names built assets by content hash, so they never change.
  res.set(http::field::cache_control, path.starts_with("/assets/") ? "public, max-age=31536000, immutable" : "no-cache");
  res.content_length(size);
  res.keep_alive(req.keep_alive());
  send(std::move(res));
}

// The connection waits for the worker's answer with its timer off (a study
// of thousands of trials takes a while the first time) and reads nothing
// more until it has sent it.
void HttpSession::answer_analyses(experiments::AnalysisRequest request) {
  stream_.expires_never();
  const auto answered = [self = shared_from_this()](experiments::AnalysisWorker::Answer a) {
    if (!a.error.empty()) {
      return self->send_json(http::status::internal_server_error, error_body("the analyses failed: " + a.error));
    }
    self->send_json(http::status::ok, a.text);
  };
  if (!app_.analyses->submit(std::move(request), answered)) {
    send_json(http::status::service_unavailable,
              error_body(std::to_string(experiments::AnalysisWorker::queue_limit) +
                         " analyses requests are already waiting or being computed: ask again once one is answered"));
  }
}

// Beast reads the file as it sends it: an export of any size costs a buffer.
void HttpSession::send_download(const FileReply& file) {
  const auto& req = parser_->get();
  beast::error_code ec;
  http::file_body::value_type body;
  body.open(file.path.c_str(), beast::file_mode::scan, ec);
  if (ec) {
    return send_json(http::status::gone, error_body("the file " + file.download_name + " is gone: " + ec.message()));
  }
  const auto size = body.size();
  http::response<http::file_body> res{std::piecewise_construct, std::make_tuple(std::move(body)),
                                      std::make_tuple(http::status::ok, req.version())};
  res.set(http::field::server, std::string("leadtime/") + version_string);
  res.set(http::field::content_type, file.content_type);
  res.set(http::field::content_disposition, "attachment; filename=\"" + file.download_name + "\"");
  res.set(http::field::cache_control, "no-store");
  res.content_length(size);
  res.keep_alive(req.keep_alive());
  send(std::move(res));
}

void HttpSession::send_json(http::status status, const std::string& body, const std::string& allow,
                            bool ask_for_token) {
  const unsigned version = parser_ ? parser_->get().version() : 11;
  const bool keep_alive = parser_ && parser_->is_done() ? parser_->get().keep_alive() : false;
  http::response<http::string_body> res{status, version};
  res.set(http::field::server, std::string("leadtime/") + version_string);
  res.set(http::field::content_type, "application/json");
  res.set(http::field::cache_control, "no-store");
  if (!allow.empty()) res.set(http::field::allow, allow);
  if (ask_for_token) res.set(http::field::www_authenticate, "Bearer realm=\"leadtime\"");
  res.keep_alive(keep_alive);
  res.body() = body;
  res.prepare_payload();
  send(std::move(res));
}

template <typename Body>
void HttpSession::send(http::response<Body>&& response) {
  auto sp = std::make_shared<http::response<Body>>(std::move(response));
  response_ = sp;
  http::async_write(stream_, *sp,
                    [self = shared_from_this(), close = sp->need_eof()](const boost::system::error_code& ec,
                                                                         std::size_t) { self->on_write(close, ec); });
}

void HttpSession::on_write(bool close, const boost::system::error_code& ec) {
  response_.reset();
  if (ec) return fail(ec, "write");
  if (close) return do_close();
  do_read();
}

void HttpSession::do_close() {
  boost::system::error_code ignored;
  stream_.socket().shutdown(asio::ip::tcp::socket::shutdown_send, ignored);
}

}  // namespace leadtime::server
