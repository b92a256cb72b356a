#include "tests/subject/subject_client.hpp"

#include <boost/asio/ip/address.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/beast/core/buffers_to_string.hpp>
#include <boost/beast/core/flat_buffer.hpp>
#include <boost/beast/core/tcp_stream.hpp>
#include <boost/beast/websocket.hpp>
#include <deque>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "tests/subject/console_frames.hpp"
#include "shared/core/error.hpp"

namespace leadtime::subject {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace websocket = beast::websocket;
using asio::ip::tcp;
using Clock = std::chrono::steady_clock;

namespace {

constexpr std::size_t message_limit = 1 << 20;  // a state frame with its trajectory is a few tens of kB
constexpr std::uint64_t reported_limit = 10;   // bad frames and server errors said one by one, then counted

bool quiet(const boost::system::error_code& ec) {
  return ec == asio::error::operation_aborted || ec == websocket::error::closed;
}

}  // namespace

// Beast's do_x / on_x shape; every handler runs on the client's one thread.
class SubjectClient::Connection : public std::enable_shared_from_this<Connection> {
  struct Outgoing {
    std::string frame;
    std::string log_line;
    bool target = false;  // an arm target (counted and logged), not a control frame such as "ready"
  };

 public:
  Connection(const ClientConfig& config, asio::io_context& ioc, std::string target)
      : config_(config), ws_(ioc), tick_(ioc), target_(std::move(target)),
        period_(std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / config.rate_hz))) {}

  void start() {
    boost::system::error_code ec;
    const auto address = asio::ip::make_address(config_.server.host, ec);
    if (ec) return fail(ec, "address");
    beast::get_lowest_layer(ws_).expires_after(config_.connect_timeout);
    beast::get_lowest_layer(ws_).async_connect(
        tcp::endpoint(address, config_.server.port),
        [self = shared_from_this()](const boost::system::error_code& e) { self->on_connect(e); });
  }

  void stop() { finish("stopped", false); }

  [[nodiscard]] const ClientSummary& summary() const noexcept { return summary_; }

 private:
  void on_connect(const boost::system::error_code& ec) {
    if (ec) return fail(ec, "connect to " + config_.server.to_string());
    boost::system::error_code ignored;
    beast::get_lowest_layer(ws_).socket().set_option(tcp::no_delay(true), ignored);
    ws_.set_option(websocket::stream_base::decorator([](websocket::request_type& req) {
      req.set(beast::http::field::user_agent, "leadtime-subject");
    }));
    const std::string path = config_.join_token.empty() ? target_ : target_ + "?token=" + config_.join_token;
    ws_.async_handshake(upgrade_response_, config_.server.to_string(), path,
                        [self = shared_from_this()](const boost::system::error_code& e) { self->on_handshake(e); });
  }

  void on_handshake(const boost::system::error_code& ec) {
    if (ec == websocket::error::upgrade_declined) {
      std::string body = upgrade_response_.body().substr(0, 300);
      if (const auto j = nlohmann::json::parse(body, nullptr, false);
          j.is_object() && j.contains("error") && j["error"].is_string()) {
        body = j["error"].get<std::string>();
      }
      return finish("the server refused the WebSocket upgrade: HTTP " + std::to_string(upgrade_response_.result_int()) +
                        (body.empty() ? std::string() : ": " + body),
                    true);
    }
    if (ec) return fail(ec, "upgrade");
    upgraded_ = true;
    beast::get_lowest_layer(ws_).expires_never();
    websocket::stream_base::timeout t = websocket::stream_base::timeout::suggested(beast::role_type::client);
    ws_.set_option(t);
    ws_.read_message_max(message_limit);
    ws_.text(true);
    started_ = Clock::now();
    next_tick_ = started_ + period_;
    do_read();
    do_tick();
  }

  double now_s() const { return std::chrono::duration<double>(Clock::now() - started_).count(); }

  void do_read() {
    ws_.async_read(buffer_, [self = shared_from_this()](const boost::system::error_code& e, std::size_t) {
      self->on_read(e);
    });
  }

  void on_read(const boost::system::error_code& ec) {
    if (ec == websocket::error::closed) {
      const std::string why(ws_.reason().reason.c_str());
      return finish("the server closed the socket" + (why.empty() ? std::string() : ": " + why), false);
    }
    if (ec) return fail(ec, "read");
    if (dead_) return;
    if (ws_.got_text()) on_text(beast::buffers_to_string(buffer_.data()));
    buffer_.consume(buffer_.size());
    if (!dead_) do_read();
  }

  void report(const char* what, std::uint64_t n, const std::string& text) {
    if (n <= reported_limit) {
      spdlog::warn("{}: {}{}", what, text, n == reported_limit ? " (counting the rest)" : "");
    }
  }

  void on_text(const std::string& text) {
    ++summary_.frames;
    ConsoleFrame frame;
    try {
      frame = parse_console_frame(text);
    } catch (const Error& e) {
      report("bad frame skipped", ++summary_.bad_frames, e.what());
      return;
    }
    if (const auto* role = std::get_if<RoleFrame>(&frame)) {
      if (role->role != "operator")
        finish("joined as " + role->role + ", not as the operator: the join token is missing or wrong", true);
    } else if (const auto* scene = std::get_if<SceneFrame>(&frame)) {
      on_scene(*scene);
    } else if (const auto* state = std::get_if<StateFrame>(&frame)) {
      on_state(*state);
    } else if (const auto* error = std::get_if<ErrorFrame>(&frame)) {
      report("the server says", ++summary_.server_errors, error->message);
    }
  }

  void on_scene(const SceneFrame& scene) {
    if (!scene.has_arm) return finish("the session's room has no arm: a synthetic subject catches, it does not drive", true);
    if (model_) return;
    intent::SubjectParams p;
    p.skill = config_.skill;
    p.seed = config_.seed;
    p.rate_hz = config_.rate_hz;
    p.home_base_m = scene.home_base_m;
    p.home_rim_m = scene.home_rim_m;
    p.target_rim_offset_m = scene.target_rim_offset_m;
    model_.emplace(p);
    spdlog::info("joined {}; the can's home: base [{:.3f}, {:.3f}, {:.3f}], rim [{:.3f}, {:.3f}, {:.3f}] m", target_,
                 p.home_base_m.x(), p.home_base_m.y(), p.home_base_m.z(), p.home_rim_m.x(), p.home_rim_m.y(),
                 p.home_rim_m.z());
  }

  void on_state(const StateFrame& state) {
    if (!model_ || !state.catching) return;
    model_->observe(view_of(state, now_s()));
    // Throws finished since joining: the outcomes' numbers beyond the one there at the start.
    const std::uint32_t last = state.last_throw.value_or(0);
    if (!first_last_throw_) first_last_throw_ = last;
    if (last > *first_last_throw_) summary_.throws_finished = last - *first_last_throw_;
    summary_.throws_caught_for = model_->throws_finished();
    // At once, not once the can is home: the site may throw again before it is.
    if (config_.throws > 0 && summary_.throws_finished >= config_.throws) {
      return finish("finished " + std::to_string(summary_.throws_finished) + " throws", false);
    }
    // A study's run waits for its operator to say "ready" (docs/console-frames.md `state.trial`): once per wait.
    const bool waiting_ready = state.trial_state == "waiting_ready";
    if (waiting_ready && !was_waiting_ready_) {
      spdlog::info("the study waits for its operator: ready");
      queue(Outgoing{R"({"type":"ready"})", "", false});
    }
    was_waiting_ready_ = waiting_ready;
  }

  void do_tick() {
    tick_.expires_at(next_tick_);
    tick_.async_wait([self = shared_from_this()](const boost::system::error_code& e) {
      if (!e) self->on_tick();
    });
  }

  void on_tick() {
    if (dead_) return;
    const auto now = Clock::now();
    next_tick_ += period_;
    if (next_tick_ <= now) next_tick_ = now + period_;  // behind: skip, never a burst
    if (model_) {
      const double t = now_s();
      send(model_->target_at(t), t);
    }
    do_tick();
  }

  void send(const intent::SubjectTarget& target, double t_s) {
    if (queue_.size() >= send_queue_limit) {
      ++summary_.targets_dropped;
      return;
    }
    const std::int64_t seq = ++sequence_;
    Outgoing out;
    out.target = true;
    out.frame = arm_target_frame(seq, t_s * 1000.0, target.base_m);
    if (config_.log != nullptr) {
      char line[300];
      std::snprintf(line, sizeof line,
                    R"({"t_s":%.4f,"seq":%lld,"throw_number":%u,"phase":"%s","base_m":[%.6f,%.6f,%.6f]})", t_s,
                    static_cast<long long>(seq), target.throw_number, std::string(intent::to_string(target.phase)).c_str(),
                    target.base_m.x(), target.base_m.y(), target.base_m.z());
      out.log_line = line;
    }
    queue(std::move(out));
  }

  void queue(Outgoing out) {
    queue_.push_back(std::move(out));
    if (!writing_) do_write();
  }

  void do_write() {
    writing_ = true;
    ws_.async_write(asio::buffer(queue_.front().frame),
                    [self = shared_from_this()](const boost::system::error_code& e, std::size_t) { self->on_write(e); });
  }

  void on_write(const boost::system::error_code& ec) {
    writing_ = false;
    if (ec) return fail(ec, "write");
    // Logged once on the socket: the log counts what the server was sent.
    if (queue_.front().target) {
      ++summary_.targets_sent;
      if (config_.log != nullptr) std::fprintf(config_.log, "%s\n", queue_.front().log_line.c_str());
    }
    queue_.pop_front();
    if (!queue_.empty()) return do_write();
    if (closing_) do_close();
  }

  void fail(const boost::system::error_code& ec, const std::string& what) {
    if (dead_ || quiet(ec)) return finish(summary_.ended.empty() ? what + ": " + ec.message() : summary_.ended, false);
    finish(what + ": " + ec.message(), true);
  }

  // Stops ticking; closes the socket once the targets queued are on it.
  void finish(const std::string& why, bool failed) {
    if (dead_) return;
    dead_ = true;
    summary_.ended = why;
    summary_.failed = failed;
    tick_.cancel();
    if (!upgraded_) {
      beast::get_lowest_layer(ws_).cancel();
      return;
    }
    closing_ = true;
    if (!writing_) do_close();
  }

  void do_close() {
    closing_ = false;
    if (!ws_.is_open()) return beast::get_lowest_layer(ws_).close();
    ws_.async_close(websocket::close_code::normal, [self = shared_from_this()](const boost::system::error_code&) {
      beast::get_lowest_layer(self->ws_).close();
    });
  }

  const ClientConfig& config_;
  websocket::stream<beast::tcp_stream> ws_;
  asio::steady_timer tick_;
  std::string target_;
  Clock::duration period_;
  Clock::time_point started_{};
  Clock::time_point next_tick_{};
  beast::flat_buffer buffer_;
  websocket::response_type upgrade_response_;
  std::optional<intent::SubjectModel> model_;
  std::optional<std::uint32_t> first_last_throw_;
  std::deque<Outgoing> queue_;
  std::int64_t sequence_ = 0;
  bool upgraded_ = false;
  bool writing_ = false;
  bool closing_ = false;
  bool dead_ = false;
  bool was_waiting_ready_ = false;
  ClientSummary summary_;
};

SubjectClient::SubjectClient(ClientConfig config) : config_(std::move(config)) {}

SubjectClient::~SubjectClient() = default;

std::string SubjectClient::target() const { return "/ws/sessions/" + std::to_string(config_.session_id); }

ClientSummary SubjectClient::run() {
  connection_ = std::make_shared<Connection>(config_, ioc_, target());
  asio::post(ioc_, [c = connection_] { c->start(); });
  ioc_.run();
  return connection_->summary();
}

void SubjectClient::stop() {
  asio::post(ioc_, [this] {
    if (connection_) connection_->stop();
  });
}

}  // namespace leadtime::subject
