#include "web/bridge/bridge_client.hpp"

#include <boost/asio/ip/address.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/beast/core/buffers_to_string.hpp>
#include <boost/beast/core/flat_buffer.hpp>
#include <boost/beast/core/tcp_stream.hpp>
#include <boost/beast/websocket.hpp>
#include <nlohmann/json.hpp>
#include <optional>
#include <spdlog/spdlog.h>

#include "web/bridge/hello_message.hpp"
#include "shared/core/error.hpp"

namespace leadtime::bridge {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace websocket = beast::websocket;
using asio::ip::tcp;

namespace {

bool quiet(const boost::system::error_code& ec) {
  return ec == asio::error::operation_aborted || ec == websocket::error::closed;
}

}  // namespace

// One attempt: connect, upgrade, hello, welcome, then frames until it fails.
// Beast's do_x / on_x shape; every handler runs on the client's one thread.
class BridgeClient::Connection : public std::enable_shared_from_this<Connection> {
 public:
  explicit Connection(BridgeClient& client) : client_(client), ws_(client.ioc_), welcome_timer_(client.ioc_) {}

  void start() {
    boost::system::error_code ec;
    const auto address = asio::ip::make_address(client_.config_.server.host, ec);
    if (ec) return fail(ec, "address");
    beast::get_lowest_layer(ws_).expires_after(client_.config_.connect_timeout);
    beast::get_lowest_layer(ws_).async_connect(
        tcp::endpoint(address, client_.config_.server.port),
        [self = shared_from_this()](const boost::system::error_code& e) { self->on_connect(e); });
  }

  [[nodiscard]] bool established() const noexcept { return established_ && !dead_; }

  // The pump's frame: written now, or kept as the next one if a write is in flight.
  void send(const bridge_wire::DeviceFrame& frame) {
    if (!established()) return;
    if (writing_) {
      if (pending_) ++client_.status_.frames_dropped;
      pending_ = frame;
      return;
    }
    do_write(frame);
  }

  // Ends the session politely (stop()).
  void close() {
    if (dead_) return;
    dead_ = true;
    welcome_timer_.cancel();
    if (!upgraded_) {
      beast::get_lowest_layer(ws_).cancel();
      return;
    }
    ws_.async_close(websocket::close_code::normal, [self = shared_from_this()](const boost::system::error_code&) {
      beast::get_lowest_layer(self->ws_).close();
    });
  }

 private:
  void on_connect(const boost::system::error_code& ec) {
    if (ec) return fail(ec, "connect");
    boost::system::error_code ignored;
    beast::get_lowest_layer(ws_).socket().set_option(tcp::no_delay(true), ignored);
    ws_.set_option(websocket::stream_base::decorator([](websocket::request_type& req) {
      req.set(beast::http::field::user_agent, "leadtime-bridge");
    }));
    const std::string host = client_.config_.server.to_string();
    ws_.async_handshake(upgrade_response_, host,
                        client_.config_.join_token.empty() ? client_.target()
                                                           : client_.target() + "?token=" + client_.config_.join_token,
                        [self = shared_from_this()](const boost::system::error_code& e) { self->on_handshake(e); });
  }

  void on_handshake(const boost::system::error_code& ec) {
    if (ec == websocket::error::upgrade_declined) {
      // The server says why in its answer (no such session, say).
      std::string body = upgrade_response_.body().substr(0, 300);
      if (const auto j = nlohmann::json::parse(body, nullptr, false); j.is_object() && j.contains("error") &&
                                                                       j["error"].is_string()) {
        body = j["error"].get<std::string>();
      }
      return lost("the server refused the WebSocket upgrade: HTTP " + std::to_string(upgrade_response_.result_int()) +
                  (body.empty() ? std::string() : ": " + body));
    }
    if (ec) return fail(ec, "upgrade");
    upgraded_ = true;
    // From here the WebSocket's own timeouts apply: pings when idle, and a
    // server silent for idle_timeout counts as gone.
    beast::get_lowest_layer(ws_).expires_never();
    websocket::stream_base::timeout t{};
    t.handshake_timeout = client_.config_.connect_timeout;
    t.idle_timeout = client_.config_.idle_timeout;
    t.keep_alive_pings = true;
    ws_.set_option(t);
    ws_.read_message_max(message_limit);
    ws_.text(true);
    ws_.async_write(asio::buffer(client_.config_.hello),
                    [self = shared_from_this()](const boost::system::error_code& e, std::size_t) {
                      self->on_hello_written(e);
                    });
  }

  void on_hello_written(const boost::system::error_code& ec) {
    if (ec) return fail(ec, "hello");
    welcome_timer_.expires_after(client_.config_.connect_timeout);
    welcome_timer_.async_wait([self = shared_from_this()](const boost::system::error_code& e) {
      if (e || self->established_ || self->dead_) return;
      self->lost("no welcome from the server within " +
                 std::to_string(self->client_.config_.connect_timeout.count()) + " ms");
    });
    do_read();
  }

  void do_read() {
    ws_.async_read(buffer_, [self = shared_from_this()](const boost::system::error_code& e, std::size_t) {
      self->on_read(e);
    });
  }

  void on_read(const boost::system::error_code& ec) {
    if (ec) {
      if (ec == websocket::error::closed && !refusal_.empty()) return lost("refused: " + refusal_);
      return fail(ec, "read");
    }
    if (dead_) return;
    if (ws_.got_text()) {
      on_text(beast::buffers_to_string(buffer_.data()));
    } else if (established_) {
      const auto data = buffer_.cdata();
      bridge_wire::Frame frame;
      const auto e = bridge_wire::decode(
          std::span<const std::byte>(static_cast<const std::byte*>(data.data()), data.size()), frame);
      const auto* handle = std::get_if<bridge_wire::HandleFrame>(&frame);
      if (e == bridge_wire::DecodeError::ok && handle != nullptr) {
        client_.publish(*handle);
      } else if (++client_.status_.bad_frames == 1) {
        spdlog::warn("bad handle frame from the server: {} (counting the rest)",
                     e == bridge_wire::DecodeError::ok ? std::string("a device frame") : std::string(to_string(e)));
      }
    }
    buffer_.consume(buffer_.size());
    if (!dead_) do_read();
  }

  void on_text(const std::string& text) {
    ServerText message;
    try {
      message = parse_server_text(text);
    } catch (const Error& e) {
      spdlog::warn("{}; ignored", e.what());
      return;
    }
    if (const auto* error = std::get_if<ServerError>(&message)) {
      const auto n = ++client_.status_.server_errors;
      if (!established_) {
        refusal_ = error->reason;  // the server closes next; said when it does
      } else if (n <= 5 || n % 100 == 0) {
        spdlog::warn("server error ({} so far): {}", n, error->reason);
      }
      return;
    }
    const auto& welcome = std::get<Welcome>(message);
    if (established_) return;
    if (welcome.session_id != client_.config_.session_id) {
      return lost("the server welcomed us to session " + std::to_string(welcome.session_id) + ", not " +
                  std::to_string(client_.config_.session_id));
    }
    established_ = true;
    welcome_timer_.cancel();
    client_.backoff_ = client_.config_.backoff_min;
    client_.last_failure_.clear();
    ++client_.status_.sessions;
    client_.status_.connected = true;
    spdlog::info("connected to ws://{}{} (session {}, mode {})", client_.config_.server.to_string(), client_.target(),
                 welcome.session_id, welcome.mode);
  }

  void do_write(const bridge_wire::DeviceFrame& frame) {
    const std::size_t n = bridge_wire::encode(frame, out_);
    if (n == 0) return;
    writing_ = true;
    ws_.binary(true);
    ws_.async_write(asio::buffer(out_.data(), n),
                    [self = shared_from_this()](const boost::system::error_code& e, std::size_t) {
                      self->on_write(e);
                    });
  }

  void on_write(const boost::system::error_code& ec) {
    writing_ = false;
    if (ec) return fail(ec, "write");
    ++client_.status_.frames_sent;
    if (pending_ && established()) {
      const bridge_wire::DeviceFrame next = *pending_;
      pending_.reset();
      do_write(next);
    }
  }

  void fail(const boost::system::error_code& ec, const char* what) {
    if (dead_) return;
    lost(quiet(ec) ? std::string(what) + ": closed" : std::string(what) + ": " + ec.message());
  }

  // The session is over: say why once, and let the client reconnect.
  void lost(const std::string& why) {
    if (dead_) return;
    dead_ = true;
    welcome_timer_.cancel();
    beast::get_lowest_layer(ws_).close();
    client_.on_session_lost(this, why);
  }

  static constexpr std::size_t message_limit = 4096;

  BridgeClient& client_;
  websocket::stream<beast::tcp_stream> ws_;
  beast::flat_buffer buffer_;
  asio::steady_timer welcome_timer_;
  std::array<std::byte, bridge_wire::max_frame_size> out_{};
  std::optional<bridge_wire::DeviceFrame> pending_;
  websocket::response_type upgrade_response_;
  std::string refusal_;
  bool upgraded_ = false;
  bool established_ = false;
  bool writing_ = false;
  bool dead_ = false;
};

BridgeClient::BridgeClient(ClientConfig config, const Clock& clock, DeviceFrameRing& outgoing, HandleMailbox& incoming,
                           ClientStatus& status)
    : config_(std::move(config)),
      clock_(clock),
      outgoing_(outgoing),
      incoming_(incoming),
      status_(status),
      reconnect_timer_(ioc_),
      pump_timer_(ioc_),
      backoff_(config_.backoff_min) {
  if (config_.session_id == 0) throw Error("session id must be a positive number");
  if (config_.hello.empty()) throw Error("the hello message is empty");
  if (config_.pump_period <= std::chrono::microseconds{0}) throw Error("the pump period must be positive");
}

BridgeClient::~BridgeClient() = default;

std::string BridgeClient::target() const { return "/ws/sessions/" + std::to_string(config_.session_id) + "/haptics"; }

void BridgeClient::run() {
  asio::post(ioc_, [this] {
    connect();
    pump_next_ = std::chrono::steady_clock::now();
    pump();
  });
  ioc_.run();
  status_.connected = false;
}

void BridgeClient::stop() {
  asio::post(ioc_, [this] {
    stopping_ = true;
    status_.connected = false;
    reconnect_timer_.cancel();
    pump_timer_.cancel();
    if (connection_) connection_->close();
    connection_.reset();
  });
}

void BridgeClient::connect() {
  if (stopping_) return;
  ++status_.attempts;
  // A local owner too: start() may fail at once, and losing the session drops connection_.
  const auto attempt = std::make_shared<Connection>(*this);
  connection_ = attempt;
  attempt->start();
}

void BridgeClient::on_session_lost(const Connection* which, const std::string& why) {
  if (which != connection_.get()) return;
  const bool was_connected = status_.connected.exchange(false);
  connection_.reset();
  if (stopping_) return;
  // Say each new reason once; a server that stays away is not a log flood.
  if (was_connected || why != last_failure_) {
    spdlog::warn("{}{}; reconnecting (backoff from {} ms)", was_connected ? "session lost: " : "", why,
                 backoff_.count());
    last_failure_ = why;
  }
  reconnect_timer_.expires_after(backoff_);
  backoff_ = std::min(backoff_ * 2, config_.backoff_max);
  reconnect_timer_.async_wait([this](const boost::system::error_code& ec) {
    if (!ec) connect();
  });
}

void BridgeClient::pump() {
  bridge_wire::DeviceFrame frame;
  const bool up = connection_ && connection_->established();
  while (outgoing_.try_pop(frame)) {
    if (up) connection_->send(frame);  // frames made while disconnected are dropped
  }
  if (stopping_) return;
  // A fixed schedule, not "period after the last one": the pump does not drift.
  const auto now = std::chrono::steady_clock::now();
  pump_next_ += config_.pump_period;
  if (pump_next_ < now) pump_next_ = now + config_.pump_period;
  pump_timer_.expires_at(pump_next_);
  pump_timer_.async_wait([this](const boost::system::error_code& ec) {
    if (!ec) pump();
  });
}

void BridgeClient::publish(const bridge_wire::HandleFrame& frame) noexcept {
  ++handles_received_;
  ++status_.frames_received;
  ReceivedHandle r;
  r.frame = frame;
  r.received_at = clock_.now();
  r.count = handles_received_;
  incoming_.publish(r);
}

}  // namespace leadtime::bridge
