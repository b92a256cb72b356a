// leadtime-bridge: the haptic bridge beside the operator's browser. Reads a
// haptic device at 1 kHz, sends its state to the session server over a
// WebSocket, and renders the virtual-coupling force from the server's handle
// frames (docs/haptic-bridge.md).

#include <pthread.h>
#include <signal.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <iostream>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>
#include <sstream>
#include <string>
#include <thread>

#include "web/bridge/bridge_client.hpp"
#include "web/bridge/bridge_core.hpp"
#include "web/bridge/device_factory.hpp"
#include "web/bridge/device_loop.hpp"
#include "web/bridge/hand_script.hpp"
#include "web/bridge/hello_message.hpp"
#include "web/bridge/monotonic_clock.hpp"
#include "shared/core/endpoint.hpp"
#include "shared/core/error.hpp"
#include "shared/core/program.hpp"
#include "shared/core/random_token.hpp"
#include "shared/core/version.hpp"

namespace {

using leadtime::Error;
namespace bridge = leadtime::bridge;
using json = nlohmann::ordered_json;  // status lines keep their "type" first
using Clock = std::chrono::steady_clock;

struct Flags {
  std::string server = "127.0.0.1:8080";
  std::uint64_t session = 0;
  std::string join_token;
  std::string device = "sim";
  double rate_hz = 1000.0;
  double stale_timeout_ms = 5.0;
  double force_limit_n = 0.0;
  std::string script = "drive-square";
  int joystick_index = 0;
  double duration_s = 0.0;
  int realtime_priority = 80;
  double status_interval_s = 2.0;
};

std::string num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

double us(std::chrono::nanoseconds t) { return static_cast<double>(t.count()) / 1000.0; }

json durations(const leadtime::HistogramSummary& d) {
  return {{"n", d.count}, {"p50", us(d.p50)}, {"p99", us(d.p99)}, {"max", us(d.max)}};
}

json counters_json(const bridge::CoreCounters& c) {
  json by_state = json::object();
  for (std::size_t i = 0; i < bridge::force_state_count; ++i) {
    by_state[std::string(bridge::to_string(static_cast<bridge::ForceState>(i)))] = c.cycles_by_state[i];
  }
  return {{"cycles", c.cycles},
          {"stale_events", c.stale_events},
          {"stale_cycles", c.cycles_by_state[static_cast<std::size_t>(bridge::ForceState::stale)]},
          {"handles_used", c.handles_seen},
          {"cycles_by_state", by_state}};
}

json client_json(const bridge::ClientStatus& s) {
  return {{"connected", s.connected.load()},      {"attempts", s.attempts.load()},
          {"sessions", s.sessions.load()},        {"frames_sent", s.frames_sent.load()},
          {"frames_received", s.frames_received.load()}, {"frames_dropped", s.frames_dropped.load()},
          {"bad_frames", s.bad_frames.load()},    {"server_errors", s.server_errors.load()}};
}

void print(const json& line) { std::cout << line.dump() << std::endl; }

void check_flags(const Flags& f) {
  if (!(f.stale_timeout_ms > 0.0 && f.stale_timeout_ms < 10.0)) {
    throw Error("--stale-timeout-ms " + num(f.stale_timeout_ms) +
                ": must be more than 0 and less than 10 (force must stop within 10 ms of losing the server)");
  }
  if (f.force_limit_n < 0.0) throw Error("--force-limit-n: must be positive");
  if (f.duration_s < 0.0) throw Error("--duration-s: must be positive (0: run until interrupted)");
  if (!(f.status_interval_s >= 0.1)) throw Error("--status-interval-s: must be at least 0.1");
}

int run_bridge(const Flags& f) {
  check_flags(f);
  const leadtime::Endpoint server = leadtime::parse_endpoint(f.server, "--server");
  bridge::DeviceOptions options;
  options.script = f.script;
  options.joystick_index = f.joystick_index;
  const auto device = bridge::make_device(f.device, options);
  const bridge::DeviceInfo& info = device->info();
  if (f.force_limit_n > 0.0 && info.renders_force && f.force_limit_n > info.force_limit_n) {
    throw Error("--force-limit-n " + num(f.force_limit_n) + ": more than the " + info.backend +
                " device's own limit of " + num(info.force_limit_n) + " N");
  }

  bridge::CoreConfig core_config;
  core_config.stale_timeout = std::chrono::nanoseconds(static_cast<std::int64_t>(f.stale_timeout_ms * 1e6));
  core_config.force_limit_n = f.force_limit_n;
  bridge::BridgeCore core(*device, core_config);

  bridge::LoopConfig loop_config;
  loop_config.rate_hz = f.rate_hz;
  loop_config.realtime_priority = f.realtime_priority;
  loop_config.status_interval = std::chrono::nanoseconds(static_cast<std::int64_t>(f.status_interval_s * 1e9));

  bridge::DeviceFrameRing outgoing;
  bridge::HandleMailbox incoming;
  bridge::ClientStatus status;
  bridge::DeviceLoop loop(core, loop_config, outgoing, incoming, status.connected);

  bridge::ClientConfig client_config;
  client_config.server = server;
  client_config.session_id = f.session;
  client_config.join_token = f.join_token;
  client_config.hello = bridge::make_hello(info, core.force_limit_n(), f.rate_hz);
  const bridge::MonotonicClock clock;
  bridge::BridgeClient client(client_config, clock, outgoing, incoming, status);

  spdlog::info("version {}: device {} ('{}', force limit {:.3g} N{}), {:g} Hz, stale timeout {:g} ms, server ws://{}{}",
               leadtime::version_string, info.backend, info.model, core.force_limit_n(),
               info.renders_force ? "" : ", not rendered", f.rate_hz, f.stale_timeout_ms, server.to_string(),
               client.target());

  // Signals go to this thread only (sigtimedwait below), never interrupting the device loop.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  std::atomic<bool> stop{false};
  std::thread network([&client] { client.run(); });
  std::thread device_thread([&loop, &stop] {
    const std::string why = loop.enter_realtime();
    if (!why.empty()) spdlog::warn("{}", why);
    loop.run(stop);
  });
  // However this function leaves, the device stops first (zero force), then the network.
  class Shutdown {
   public:
    Shutdown(std::atomic<bool>& stop, std::thread& device, bridge::BridgeClient& client, std::thread& network)
        : stop_(stop), device_(device), client_(client), network_(network) {}
    ~Shutdown() { now(); }
    Shutdown(const Shutdown&) = delete;
    Shutdown& operator=(const Shutdown&) = delete;
    void now() {
      stop_ = true;
      if (device_.joinable()) device_.join();
      client_.stop();
      if (network_.joinable()) network_.join();
    }

   private:
    std::atomic<bool>& stop_;
    std::thread& device_;
    bridge::BridgeClient& client_;
    std::thread& network_;
  } shutdown(stop, device_thread, client, network);

  const auto started = Clock::now();
  const auto deadline = f.duration_s > 0.0 ? started + std::chrono::duration_cast<Clock::duration>(
                                                           std::chrono::duration<double>(f.duration_s))
                                           : Clock::time_point::max();
  int signal_number = 0;
  bridge::LoopSummary summary;
  while (Clock::now() < deadline) {
    const timespec poll{0, 100'000'000};
    const int s = sigtimedwait(&signals, nullptr, &poll);
    if (s == SIGINT || s == SIGTERM) {
      signal_number = s;
      break;
    }
    if (loop.summaries().take(summary)) {
      json line{{"type", "status"},
                {"t_s", std::chrono::duration<double>(Clock::now() - started).count()},
                {"state", bridge::to_string(summary.state)},
                {"engaged", summary.engaged},
                {"force_n", summary.force_n},
                {"rate_hz", summary.rate_hz},
                {"period_us", durations(summary.period)},
                {"busy_us", durations(summary.busy)},
                {"round_trip_us", durations(summary.round_trip)},
                {"overruns", summary.overruns},
                {"queue_full", summary.queue_full}};
      line.update(counters_json(summary.counters));
      line.update(client_json(status));
      print(line);
    }
  }

  shutdown.now();
  json final_line{{"type", "final"},
                  {"t_s", std::chrono::duration<double>(Clock::now() - started).count()},
                  {"reason", signal_number != 0 ? "signal" : "duration"}};
  final_line.update(counters_json(core.counters()));
  final_line.update(client_json(status));
  print(final_line);
  return 0;
}

std::string device_list() {
  std::string out;
  for (const auto& b : bridge::device_backends()) {
    out += "  " + b.name + std::string(10 - std::min<std::size_t>(9, b.name.size()), ' ') + b.description +
           (b.built_in ? "" : " [not built in]") + "\n";
  }
  return out;
}

std::string script_list() {
  std::string out;
  for (const auto& n : bridge::HandScript::builtin_names()) out += (out.empty() ? "" : ", ") + n;
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  leadtime::Program program(
      "leadtime-bridge",
      "leadtime-bridge: connects a haptic device to a Leadtime session server. Reads the device every cycle,\n"
      "sends its state to ws://SERVER/ws/sessions/ID/haptics, and renders the virtual-coupling force toward the\n"
      "server's handle. The force drops to zero within the stale timeout of the last handle frame, whenever the\n"
      "server is away or the device is not engaged. Prints a JSON status line to stdout every few seconds.\n"
      "Protocol and backends: docs/haptic-bridge.md.");
  CLI::App& app = program.flags();
  app.footer("Devices:\n" + device_list() + "\nBuilt-in sim scripts: " + script_list() +
             "; or a file of 't x y z' lines (s, m).\n\n"
             "Examples:\n"
             "  leadtime-bridge --session 1                               # simulated device, driving a square\n"
             "  leadtime-bridge --session 1 --device joystick             # a game pad; hold A to engage\n"
             "  leadtime-bridge --server 192.168.1.20:8080 --session 3 --device spacenav\n"
             "  leadtime-bridge --session 1 --script push-forward --duration-s 10 --realtime-priority 0");
  Flags f;
  app.add_option("--server", f.server, "the session server's HOST:PORT (numeric address)")->capture_default_str();
  app.add_option("--session", f.session, "the session to drive (its number in the API)")
      ->required()
      ->check(CLI::PositiveNumber);
  app.add_option("--join-token", f.join_token,
                 "the session's join token (POST /api/sessions gives it); not needed in an open practice room")
      ->envname("LEADTIME_JOIN_TOKEN")
      ->check([](const std::string& t) { return leadtime::join_token_problem(t); });
  app.add_option("--device", f.device, "device backend (see Devices below)")->capture_default_str();
  app.add_option("--rate-hz", f.rate_hz, "device cycles per second")
      ->check(CLI::Range(50.0, 10000.0))
      ->capture_default_str();
  app.add_option("--stale-timeout-ms", f.stale_timeout_ms,
                 "render zero force when the newest handle frame is older than this (under 10)")
      ->capture_default_str();
  app.add_option("--force-limit-n", f.force_limit_n, "largest force to render [N] (default: the device's own)");
  app.add_option("--script", f.script, "sim: built-in hand script or waypoint file")->capture_default_str();
  app.add_option("--joystick-index", f.joystick_index, "joystick: SDL index of the game controller")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--duration-s", f.duration_s, "stop after this many seconds (0: run until interrupted)");
  app.add_option("--realtime-priority", f.realtime_priority, "SCHED_FIFO priority of the device loop (0: don't ask)")
      ->check(CLI::Range(0, 99))
      ->capture_default_str();
  app.add_option("--status-interval-s", f.status_interval_s, "seconds between JSON status lines")
      ->capture_default_str();
  return program.run(argc, argv, [&] { return run_bridge(f); });
}
