#include "server/http/http_session.hpp"

#include <boost/asio/dispatch.hpp>
#include <boost/beast/websocket/rfc6455.hpp>
#include <spdlog/spdlog.h>

#include "server/experiments/analysis_worker.hpp"
#include "server/http/api_router.hpp"
#include "server/http/json_text.hpp"
#include "server/http/socket_failure.hpp"
#include "server/http/static_files.hpp"
#include "shared/core/version.hpp"

namespace leadtime::server {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using nlohmann::json;

namespace {

void fail(const boost::system::error_code& ec, const char* what) { report_socket_failure("http", ec, what); }

// A request target's path and its query (without the '?').
struct Target {
  std::string_view path;
  std::string_view query;
};
Target split_target(beast::string_view target_view) {
  const std::string_view target(target_view.data(), target_view.size());
  const auto q = target.find('?');
  if (q == std::string_view::npos) return {target, {}};
  return {target.substr(0, q), target.substr(q + 1)};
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
    spdlog::error("http: internal error: {}", e.what());
    send_json(http::status::internal_server_error, error_body(std::string("internal error: ") + e.what()));
  }
}

void HttpSession::upgrade_to_websocket() {
  const Target target = split_target(parser_->get().target());
  if (const auto refused = answer_upgrade(target.path, target.query, app_, *this)) {
    send_json(refused->status, json_text(refused->body));
  }
}

// Once upgraded the connection no longer belongs to this HTTP session.
asio::ip::tcp::socket HttpSession::take_socket() {
  stream_.expires_never();
  return stream_.release_socket();
}

http::request<http::string_body> HttpSession::take_request() {
  return parser_->release();
}

void HttpSession::handle_request() {
  const auto& req = parser_->get();
  const auto [path, query] = split_target(req.target());
  if (path.starts_with("/api/") || path == "/api") {
    const auto authorization = req[http::field::authorization];
    ApiResponse r =
        answer_api(req.method(), path, query, req.body(), {authorization.data(), authorization.size()}, app_);
    if (r.file) return send_download(*r.file);
    if (r.analyses) return answer_analyses(std::move(*r.analyses));
    return send_json(r.status, json_text(r.body), r.allow, r.status == http::status::unauthorized);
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
  const std::string_view path = split_target(req.target()).path;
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
                       error_body("the console is not built on this server (run scripts/setup.sh, or pass "
                                  "--web-root)"));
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
