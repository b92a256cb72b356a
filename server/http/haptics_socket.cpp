#include "server/http/haptics_socket.hpp"

#include <array>
#include <ctime>
#include <nlohmann/json.hpp>
#include <span>

#include "server/config/json_fields.hpp"
#include "server/http/json_text.hpp"
#include "shared/core/error.hpp"
#include "shared/core/utc_text.hpp"
#include "shared/protocol/bridge_wire.hpp"

namespace leadtime::server {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace websocket = beast::websocket;
using nlohmann::json;

namespace {

std::string error_text(const std::string& message) { return json_text(json{{"type", "error"}, {"error", message}}); }

// The hello: what device the bridge has. Throws leadtime::Error naming the field.
BridgeInfo parse_hello(std::string_view text) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception&) {
    throw Error("the hello is not valid JSON (or holds a number out of range)");
  }
  if (!j.is_object()) throw Error("the hello must be a JSON object");
  JsonFields f(j, "hello: ");
  if (f.required_text("type", 32) != "hello") f.fail("type", "must be \"hello\" (the first message)");
  BridgeInfo b;
  b.device = f.required_text("device", 64);
  b.name = f.text("name", 128).value_or(b.device);
  b.force_limit_n = f.required_number("force_limit_n", 0.0, 1000.0);
  b.rate_hz = f.required_number("rate_hz", 1.0, 20000.0);
  if (const json* w = f.object("workspace_m")) {
    // Accepted for the record; the server's handle keeps to its own workspace.
    JsonFields ws(*w, "hello: workspace_m: ");
    for (const char* axis : {"x", "y", "z"}) {
      if (const json* range = ws.any(axis)) {
        if (!range->is_array() || range->size() != 2 || !(*range)[0].is_number() || !(*range)[1].is_number() ||
            (*range)[0].get<double>() >= (*range)[1].get<double>()) {
          ws.fail(axis, "must be [min, max] in metres with min < max");
        }
      }
    }
    ws.finish();
  }
  f.finish();
  return b;
}

}  // namespace

HapticsSocket::HapticsSocket(asio::ip::tcp::socket&& socket, std::shared_ptr<Session> session)
    : FrameSocket(std::move(socket), "haptic bridge", {queue_limit, message_limit, 0}), session_(std::move(session)) {}

HapticsSocket::~HapticsSocket() { detach(); }

void HapticsSocket::detach() {
  if (!attached_) return;
  attached_ = false;
  session_->detach_bridge();
}

void HapticsSocket::on_message(std::string_view bytes, bool text) {
  if (!text) return on_binary(bytes);
  if (attached_) return send_text(error_text("only binary device frames are expected after the hello"));
  on_hello(bytes);
}

void HapticsSocket::on_hello(std::string_view text) {
  BridgeInfo info;
  try {
    info = parse_hello(text);
  } catch (const Error& e) {
    return refuse(websocket::close_code::policy_error, e.what());
  }
  info.connected_at = utc_text(std::chrono::system_clock::now());
  if (const Admission attached = session_->attach_bridge(info); !attached) {
    return refuse(attached.reason() == Refused::busy ? websocket::close_code::try_again_later
                                                     : websocket::close_code::going_away,
                  attached.message());
  }
  attached_ = true;
  join_generation_ = session_->join_generation();
  send_text(json_text(json{{"type", "welcome"}, {"session_id", session_->info().id}, {"mode", session_->catching() ? "catching" : "driving"}}));
}

void HapticsSocket::on_binary(std::string_view bytes) {
  if (!attached_) return refuse(websocket::close_code::policy_error, "send the JSON hello before any device frame");
  if (session_->join_generation() != join_generation_) {
    detach();
    return refuse(websocket::close_code::policy_error,
                  "the join link was re-issued: join again with the new token (--join-token)");
  }
  bridge_wire::Frame frame;
  const auto e = bridge_wire::decode(std::as_bytes(std::span(bytes.data(), bytes.size())), frame);
  const auto* device = std::get_if<bridge_wire::DeviceFrame>(&frame);
  if (e != bridge_wire::DecodeError::ok || device == nullptr) {
    ++bad_frames_;
    const std::string why = e != bridge_wire::DecodeError::ok ? std::string(bridge_wire::to_string(e))
                                                              : std::string("a handle frame is the server's to send");
    if (bad_frames_ >= bad_frame_limit) {
      return refuse(websocket::close_code::policy_error, "too many bad device frames; the last: " + why);
    }
    if (bad_frames_ == 1 || bad_frames_ % 10 == 0) send_text(error_text("bad device frame: " + why));
    return;
  }
  session_->on_device_frame(*device);
  send_handle();
}

// The newest handle state answers the device frame; a newer one replaces it while it waits.
void HapticsSocket::send_handle() {
  std::array<std::byte, bridge_wire::max_frame_size> out{};
  const std::size_t n = bridge_wire::encode(session_->latest_handle(), out);
  if (n == 0) return;
  send(std::make_shared<const std::string>(reinterpret_cast<const char*>(out.data()), n), FrameKind::state,
       Encoding::binary);
}

void HapticsSocket::send_text(std::string text) {
  send(std::make_shared<const std::string>(std::move(text)), FrameKind::message);
}

void HapticsSocket::refuse(websocket::close_code code, const std::string& reason) {
  detach();
  send_text(error_text(reason));
  // A close reason is at most 123 bytes; the message above has it whole.
  close(websocket::close_reason(code, reason.substr(0, 120)));
}

}  // namespace leadtime::server
