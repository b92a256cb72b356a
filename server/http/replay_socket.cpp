#include "server/http/replay_socket.hpp"

#include <boost/asio/dispatch.hpp>
#include <boost/beast/core/buffers_to_string.hpp>
#include <cmath>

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

void ReplayClock::advance(double wall_s, double duration_s) noexcept {
  if (paused) return;
  position_s += wall_s * speed;
  if (position_s >= duration_s) {
    position_s = duration_s;
    paused = true;  // at the end it waits, to be sought back or closed
  }
}

std::string apply_replay_control(std::string_view text, double duration_s, ReplayClock& clock) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    return std::string("not JSON: ") + e.what();
  }
  if (!j.is_object()) return "a replay control is a JSON object";
  try {
    JsonFields f(j, "");
    const std::string type = f.required_text("type", 32);
    if (type != "replay") f.fail("type", "must be \"replay\" on a replay socket");
    ReplayClock next = clock;
    if (const auto speed = f.number("speed", ReplayClock::min_speed, ReplayClock::max_speed)) next.speed = *speed;
    if (const json* paused = f.any("paused")) {
      if (!paused->is_boolean()) f.fail("paused", "must be true or false");
      next.paused = paused->get<bool>();
    }
    if (const auto seek = f.number("seek_s", 0.0, duration_s)) next.position_s = *seek;
    f.finish();
    clock = next;
  } catch (const Error& e) {
    return e.what();
  }
  return {};
}

ReplaySocket::ReplaySocket(asio::ip::tcp::socket&& socket, experiments::Replay replay,
                           std::shared_ptr<const std::string> scene, json about)
    : ws_(std::move(socket)),
      timer_(ws_.get_executor()),
      replay_(std::move(replay)),
      scene_(std::move(scene)),
      about_(std::move(about)) {}

void ReplaySocket::run(beast::http::request<beast::http::string_body> upgrade) {
  boost::system::error_code ignored;
  beast::get_lowest_layer(ws_).socket().set_option(asio::ip::tcp::no_delay(true), ignored);
  ws_.set_option(socket_timeouts());
  ws_.read_message_max(message_limit);
  websocket_io::async_accept(ws_, std::make_shared<const websocket_io::Request>(std::move(upgrade)),
                             {shared_from_this(), [](ReplaySocket& s, const auto& ec, std::size_t) { s.on_accept(ec); }});
}

void ReplaySocket::on_accept(const boost::system::error_code& ec) {
  if (ec) return report_socket_failure("replay", ec, "accept");
  open_ = true;
  send(std::make_shared<const std::string>(json_text(json{{"type", "role"}, {"role", "observer"}})), false);
  if (scene_) send(scene_, false);
  last_tick_ = std::chrono::steady_clock::now();
  do_read();
  tick();
}

void ReplaySocket::do_read() {
  websocket_io::async_read(ws_, buffer_,
                           {shared_from_this(), [](ReplaySocket& s, const auto& ec, std::size_t n) { s.on_read(ec, n); }});
}

void ReplaySocket::on_read(const boost::system::error_code& ec, std::size_t) {
  if (ec) {
    open_ = false;
    timer_.cancel();
    return report_socket_failure("replay", ec, "read");
  }
  const std::string text = beast::buffers_to_string(buffer_.data());
  buffer_.consume(buffer_.size());
  const std::string refused = ws_.got_text() ? apply_replay_control(text, replay_.duration_s(), clock_)
                                             : std::string("binary frames are not understood; send JSON text");
  if (!refused.empty()) {
    send(std::make_shared<const std::string>(json_text(json{{"type", "error"}, {"message", refused}})), false);
  }
  do_read();
}

void ReplaySocket::tick() {
  if (!open_) return;
  const auto now = std::chrono::steady_clock::now();
  clock_.advance(std::chrono::duration<double>(now - last_tick_).count(), replay_.duration_s());
  last_tick_ = now;
  json frame = replay_.frame_at(clock_.position_s, ++seq_);
  json& r = frame["replay"];
  r["speed"] = clock_.speed;
  r["paused"] = clock_.paused;
  r.update(about_);
  send(std::make_shared<const std::string>(json_text(frame)), true);
  timer_.expires_after(frame_period);
  timer_.async_wait([self = shared_from_this()](const boost::system::error_code& ec) {
    if (!ec) self->tick();
  });
}

void ReplaySocket::send(std::shared_ptr<const std::string> frame, bool state) {
  if (!open_) return;
  // A state frame still waiting is stale: the newer one takes its place.
  if (state && queue_.size() > 1 && queue_.back().second) {
    queue_.back().first = std::move(frame);
    return;
  }
  queue_.emplace_back(std::move(frame), state);
  if (queue_.size() == 1) do_write();
}

void ReplaySocket::do_write() {
  ws_.text(true);
  websocket_io::async_write(ws_, asio::buffer(*queue_.front().first),
                            {shared_from_this(), [](ReplaySocket& self, const auto& ec, std::size_t) {
                               if (ec) {
                                 self.open_ = false;
                                 self.queue_.clear();
                                 self.timer_.cancel();
                                 return report_socket_failure("replay", ec, "write");
                               }
                               self.queue_.pop_front();
                               if (!self.queue_.empty()) self.do_write();
                             }});
}

}  // namespace leadtime::server
