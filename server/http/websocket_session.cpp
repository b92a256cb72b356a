#include "server/http/websocket_session.hpp"

#include <boost/asio/dispatch.hpp>
#include <boost/beast/core/buffers_to_string.hpp>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "server/http/input_message.hpp"
#include "server/http/json_text.hpp"
#include "server/http/socket_failure.hpp"
#include "server/http/socket_timeouts.hpp"
#include "server/http/websocket_io.hpp"

namespace leadtime::server {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace websocket = beast::websocket;

namespace {

void fail(const boost::system::error_code& ec, const char* what) { report_socket_failure("websocket", ec, what); }

}  // namespace

WebSocketSession::WebSocketSession(asio::ip::tcp::socket&& socket, std::shared_ptr<Session> session,
                                   bool operates)
    : ws_(std::move(socket)), session_(std::move(session)), operates_(operates) {}

void WebSocketSession::run(beast::http::request<beast::http::string_body> upgrade) {
  boost::system::error_code ignored;
  auto& socket = beast::get_lowest_layer(ws_).socket();
  socket.set_option(asio::ip::tcp::no_delay(true), ignored);
  // A small kernel send buffer, so a console that falls behind is not fed
  // seconds of old state from there either: the frames wait here, where a
  // newer one replaces them.
  socket.set_option(asio::socket_base::send_buffer_size(send_buffer_bytes), ignored);
  ws_.set_option(socket_timeouts());
  ws_.read_message_max(message_limit);
  websocket_io::async_accept(ws_, std::make_shared<const websocket_io::Request>(std::move(upgrade)),
                             {shared_from_this(), [](WebSocketSession& s, const auto& ec, std::size_t) { s.on_accept(ec); }});
}

void WebSocketSession::on_accept(const boost::system::error_code& ec) {
  if (ec) return fail(ec, "accept");
  open_ = true;
  // First the console learns whether it operates or watches.
  const nlohmann::json role = {{"type", "role"}, {"role", operates_ ? "operator" : "observer"}};
  send_frame(std::make_shared<const std::string>(json_text(role)), FrameKind::message);
  if (const Admission added = session_->add_sink(shared_from_this()); !added) {
    if (added.reason() != Refused::too_many) return session_ended();
    closing_ = true;
    websocket_io::async_close(ws_, websocket::close_reason(websocket::close_code::try_again_later, added.message()),
                              {shared_from_this(), [](WebSocketSession&, const auto&, std::size_t) {}});
    return;
  }
  do_read();
}

void WebSocketSession::do_read() {
  websocket_io::async_read(ws_, buffer_,
                           {shared_from_this(), [](WebSocketSession& s, const auto& ec, std::size_t n) { s.on_read(ec, n); }});
}

void WebSocketSession::on_read(const boost::system::error_code& ec, std::size_t) {
  if (ec) {
    open_ = false;
    return fail(ec, "read");
  }
  if (!ws_.got_text()) {
    send_error("binary frames are not understood; send JSON text");
  } else {
    const std::string text = beast::buffers_to_string(buffer_.data());
    auto parsed = parse_input_message(text);
    if (!operates_ && !std::holds_alternative<std::string>(parsed)) {
      send_error("this console observes: it joined without session " + std::to_string(session_->info().id) +
                 "'s join token, so its input is ignored (join with /?session=ID&token=JOIN_TOKEN)");
    } else if (const auto* input = std::get_if<OperatorInput>(&parsed)) {
      refuse_unless_taken(session_->apply_input(*input));
    } else if (const auto* target = std::get_if<ArmTargetInput>(&parsed)) {
      refuse_unless_taken(session_->apply_arm_target(*target));
    } else if (const auto* info = std::get_if<ClientInfo>(&parsed)) {
      refuse_unless_taken(session_->apply_client_info(*info));
    } else {
      send_error(std::get<std::string>(parsed));
    }
  }
  buffer_.consume(buffer_.size());
  do_read();
}

void WebSocketSession::refuse_unless_taken(const Admission& admission) {
  if (!admission) send_error(admission.message());
}

void WebSocketSession::send_error(const std::string& message) {
  const nlohmann::json frame = {{"type", "error"}, {"message", message}};
  send_frame(std::make_shared<const std::string>(json_text(frame)), FrameKind::message);
}

void WebSocketSession::send_frame(std::shared_ptr<const std::string> frame, FrameKind kind) {
  if (!open_ || closing_) return;
  if (kind == FrameKind::state) {
    // A state frame still waiting (not the one being written) is stale now: replace it.
    for (auto it = queue_.size() > 1 ? queue_.begin() + 1 : queue_.end(); it != queue_.end(); ++it) {
      if (it->kind == FrameKind::state) {
        it->frame = std::move(frame);
        return;
      }
    }
  }
  if (queue_.size() >= queue_limit) {
    // queue_.front() is being written; the next one is the stalest waiting.
    queue_.erase(queue_.begin() + 1);
  }
  queue_.push_back({std::move(frame), kind});
  if (queue_.size() == 1) do_write();
}

void WebSocketSession::session_ended() {
  if (!open_ || closing_) return;
  closing_ = true;
  websocket_io::async_close(ws_, websocket::close_reason(websocket::close_code::normal, "session ended"),
                            {shared_from_this(), [](WebSocketSession&, const auto&, std::size_t) {}});
}

void WebSocketSession::do_write() {
  ws_.text(true);
  websocket_io::async_write(ws_, asio::buffer(*queue_.front().frame),
                            {shared_from_this(), [](WebSocketSession& s, const auto& ec, std::size_t n) { s.on_write(ec, n); }});
}

void WebSocketSession::on_write(const boost::system::error_code& ec, std::size_t) {
  if (ec) {
    open_ = false;
    queue_.clear();
    return fail(ec, "write");
  }
  queue_.pop_front();
  if (!queue_.empty() && !closing_) do_write();
}

}  // namespace leadtime::server
