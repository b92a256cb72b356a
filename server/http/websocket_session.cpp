#include "server/http/websocket_session.hpp"

#include <spdlog/spdlog.h>

#include <nlohmann/json.hpp>

#include "server/http/input_message.hpp"
#include "server/http/json_text.hpp"

namespace leadtime::server {

namespace websocket = boost::beast::websocket;

WebSocketSession::WebSocketSession(boost::asio::ip::tcp::socket&& socket, std::shared_ptr<Session> session,
                                   bool operates, std::chrono::milliseconds stall_timeout)
    : FrameSocket(
          std::move(socket), "websocket",
          {queue_limit, message_limit, send_buffer_bytes, operates ? std::chrono::milliseconds{0} : stall_timeout}),
      session_(std::move(session)),
      operates_(operates) {}

void WebSocketSession::on_open() {
  // First the console learns whether it operates or watches.
  const nlohmann::json role = {{"type", "role"}, {"role", operates_ ? "operator" : "observer"}};
  send(std::make_shared<const std::string>(json_text(role)), FrameKind::message);
  const ConsoleRole slot = operates_ ? ConsoleRole::operator_console : ConsoleRole::observer;
  if (const Admission added = session_->add_sink(self<WebSocketSession>(), slot, peer_address()); !added) {
    if (added.reason() != Refused::too_many) return session_ended();
    return close(websocket::close_reason(websocket::close_code::try_again_later, added.message()));
  }
}

void WebSocketSession::on_message(std::string_view bytes, bool text) {
  if (!text) return send_error("binary frames are not understood; send JSON text");
  auto parsed = parse_input_message(bytes);
  if (!operates_ && !std::holds_alternative<std::string>(parsed)) {
    send_error("this console observes: it joined without session " + std::to_string(session_->info().id) +
               "'s join token, so its input is ignored (join with /?session=ID&token=JOIN_TOKEN)");
  } else if (const auto* input = std::get_if<OperatorInput>(&parsed)) {
    refuse_unless_taken(session_->apply_input(*input));
  } else if (const auto* target = std::get_if<ArmTargetInput>(&parsed)) {
    refuse_unless_taken(session_->apply_arm_target(*target));
  } else if (const auto* info = std::get_if<ClientInfo>(&parsed)) {
    refuse_unless_taken(session_->apply_client_info(*info));
  } else if (std::holds_alternative<ReadyMessage>(parsed)) {
    refuse_unless_taken(session_->mark_operator_ready());
  } else {
    send_error(std::get<std::string>(parsed));
  }
}

void WebSocketSession::on_stalled() {
  session_->count_slow_console();
  // Once per console, and the observers of a session are bounded: rare enough to write at once.
  spdlog::info("session {}: an observer at {} stopped reading its frames; closed", session_->info().id, peer_address());
}

void WebSocketSession::refuse_unless_taken(const Admission& admission) {
  if (!admission) send_error(admission.message());
}

void WebSocketSession::send_error(const std::string& message) {
  const nlohmann::json frame = {{"type", "error"}, {"message", message}};
  send(std::make_shared<const std::string>(json_text(frame)), FrameKind::message);
}

void WebSocketSession::send_frame(std::shared_ptr<const std::string> frame, FrameKind kind) {
  send(std::move(frame), kind);
}

void WebSocketSession::session_ended() {
  close(websocket::close_reason(websocket::close_code::normal, "session ended"));
}

void WebSocketSession::access_revoked(const std::string& why) {
  // It no longer operates: whatever it still sends is refused until it closes.
  operates_ = false;
  send_error(why);
  // A close reason is at most 123 bytes; the error frame has it whole.
  close(websocket::close_reason(websocket::close_code::policy_error, why.substr(0, 120)));
}

}  // namespace leadtime::server
