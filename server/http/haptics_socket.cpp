#include "server/http/haptics_socket.hpp"

#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core/buffers_to_string.hpp>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "server/config/json_fields.hpp"
#include "server/http/json_text.hpp"
#include "server/http/socket_failure.hpp"
#include "server/http/socket_timeouts.hpp"
#include "server/http/websocket_io.hpp"
#include "shared/core/error.hpp"

namespace leadtime::server {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace websocket = beast::websocket;
using nlohmann::json;

namespace {

void fail(const boost::system::error_code& ec, const char* what) { report_socket_failure("haptic bridge", ec, what); }

std::string error_text(const std::string& message) { return json_text(json{{"type", "error"}, {"error", message}}); }

// The hello: what device the bridge has. Throws leadtime::Error naming the field.
BridgeInfo parse_hello(const std::string& text) {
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

std::string utc_now() {
  const auto now = std::chrono::system_clock::now();
  const std::time_t t = std::chrono::system_clock::to_time_t(now);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char out[32];
  std::strftime(out, sizeof out, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return out;
}

}  // namespace

HapticsSocket::HapticsSocket(asio::ip::tcp::socket&& socket, std::shared_ptr<Session> session)
    : ws_(std::move(socket)), session_(std::move(session)) {}

HapticsSocket::~HapticsSocket() { detach(); }

void HapticsSocket::detach() {
  if (!attached_) return;
  attached_ = false;
  session_->detach_bridge();
}

void HapticsSocket::run(beast::http::request<beast::http::string_body> upgrade) {
  boost::system::error_code ignored;
  beast::get_lowest_layer(ws_).socket().set_option(asio::ip::tcp::no_delay(true), ignored);
  ws_.set_option(socket_timeouts());
  ws_.read_message_max(message_limit);
  websocket_io::async_accept(ws_, std::make_shared<const websocket_io::Request>(std::move(upgrade)),
                             {shared_from_this(), [](HapticsSocket& s, const auto& ec, std::size_t) { s.on_accept(ec); }});
}

void HapticsSocket::on_accept(const boost::system::error_code& ec) {
  if (ec) return fail(ec, "accept");
  do_read();
}

void HapticsSocket::do_read() {
  websocket_io::async_read(ws_, buffer_,
                           {shared_from_this(), [](HapticsSocket& s, const auto& ec, std::size_t n) { s.on_read(ec, n); }});
}

void HapticsSocket::on_read(const boost::system::error_code& ec, std::size_t) {
  if (ec) {
    detach();
    return fail(ec, "read");
  }
  if (closing_) return;
  if (ws_.got_text()) {
    const std::string text = beast::buffers_to_string(buffer_.data());
    buffer_.consume(buffer_.size());
    if (attached_) {
      send_text(error_text("only binary device frames are expected after the hello"));
    } else {
      on_hello(text);
    }
  } else {
    on_binary();
    buffer_.consume(buffer_.size());
  }
  if (!closing_) do_read();
}

void HapticsSocket::on_hello(const std::string& text) {
  BridgeInfo info;
  try {
    info = parse_hello(text);
  } catch (const Error& e) {
    return refuse(websocket::close_code::policy_error, e.what());
  }
  info.connected_at = utc_now();
  if (const Admission attached = session_->attach_bridge(info); !attached) {
    return refuse(attached.reason() == Refused::busy ? websocket::close_code::try_again_later
                                                     : websocket::close_code::going_away,
                  attached.message());
  }
  attached_ = true;
  send_text(json_text(json{{"type", "welcome"}, {"session_id", session_->info().id}, {"mode", session_->catching() ? "catching" : "driving"}}));
}

void HapticsSocket::on_binary() {
  if (!attached_) return refuse(websocket::close_code::policy_error, "send the JSON hello before any device frame");
  const auto data = buffer_.cdata();
  bridge_wire::Frame frame;
  const auto e =
      bridge_wire::decode(std::span<const std::byte>(static_cast<const std::byte*>(data.data()), data.size()), frame);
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

void HapticsSocket::send_handle() {
  handle_pending_ = true;
  do_write();
}

void HapticsSocket::send_text(std::string text) {
  if (texts_.size() >= text_queue_limit) return;  // a bridge that does not read its errors loses some
  texts_.push_back(std::move(text));
  do_write();
}

void HapticsSocket::do_write() {
  if (writing_ || close_sent_) return;
  if (!texts_.empty()) {
    writing_ = true;
    ws_.text(true);
    websocket_io::async_write(ws_, asio::buffer(texts_.front()),
                              {shared_from_this(), [](HapticsSocket& s, const auto& ec, std::size_t) { s.on_write(ec, true); }});
    return;
  }
  if (closing_) {
    close_sent_ = true;
    websocket_io::async_close(ws_, close_reason_, {shared_from_this(), [](HapticsSocket&, const auto&, std::size_t) {}});
    return;
  }
  if (!handle_pending_) return;
  // The newest handle state answers however many device frames came meanwhile.
  handle_pending_ = false;
  const std::size_t n = bridge_wire::encode(session_->latest_handle(), frame_out_);
  if (n == 0) return;
  writing_ = true;
  ws_.binary(true);
  websocket_io::async_write(ws_, asio::buffer(frame_out_.data(), n),
                            {shared_from_this(), [](HapticsSocket& s, const auto& ec, std::size_t) { s.on_write(ec, false); }});
}

void HapticsSocket::on_write(const boost::system::error_code& ec, bool was_text) {
  writing_ = false;
  if (was_text && !texts_.empty()) texts_.pop_front();
  if (ec) {
    detach();
    texts_.clear();
    return fail(ec, "write");
  }
  do_write();
}

void HapticsSocket::refuse(websocket::close_code code, const std::string& reason) {
  detach();
  if (closing_) return;
  send_text(error_text(reason));
  closing_ = true;
  // A close reason is at most 123 bytes; the message above has it whole.
  close_reason_ = websocket::close_reason(code, reason.substr(0, 120));
  do_write();
}

}  // namespace leadtime::server
