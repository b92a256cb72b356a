#pragma once

// One HTTP connection: reads requests, answers the API (api_router.hpp) and
// the console's files, and hands a WebSocket upgrade to the socket its
// route makes (socket_routes.hpp).

#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core/flat_buffer.hpp>
#include <boost/beast/core/tcp_stream.hpp>
#include <boost/beast/http.hpp>
#include <memory>
#include <optional>

#include "server/http/app_context.hpp"
#include "server/http/handoff.hpp"
#include "server/http/route_replies.hpp"

namespace leadtime::server {

class HttpSession : public std::enable_shared_from_this<HttpSession>, private Handoff {
 public:
  static constexpr std::size_t body_limit = 64 * 1024;

  HttpSession(boost::asio::ip::tcp::socket&& socket, AppContext& app);
  void run();

 private:
  void do_read();
  void on_read(const boost::system::error_code& ec, std::size_t bytes);
  void upgrade_to_websocket();
  void handle_request();
  void serve_static();
  boost::asio::ip::tcp::socket take_socket() override;
  boost::beast::http::request<boost::beast::http::string_body> take_request() override;
  void send_json(boost::beast::http::status status, const std::string& body, const std::string& allow = "",
                 bool ask_for_token = false);
  void send_download(const FileReply& file);
  void answer_analyses(experiments::AnalysisRequest request);
  template <typename Body>
  void send(boost::beast::http::response<Body>&& response);
  void on_write(bool close, const boost::system::error_code& ec);
  void do_close();

  boost::beast::tcp_stream stream_;
  boost::beast::flat_buffer buffer_;
  std::optional<boost::beast::http::request_parser<boost::beast::http::string_body>> parser_;
  std::shared_ptr<void> response_;  // keeps the response alive while it is written
  AppContext& app_;
};

}  // namespace leadtime::server
