#pragma once

// One session's network shell on the server's io_context thread, in a
// driving or a catching room alike: the UDP socket to its robot agent, a
// 1 kHz tick that runs the SessionCore (the link, the room and its
// predictor), optional link emulation, the state stream to every console
// watching; and, while a haptic bridge is attached, the session's haptics
// thread, which runs the force laws and talks to the rest only through
// lock-free channels (docs/architecture.md).

#include <array>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/udp.hpp>
#include <chrono>
#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "server/config/server_config.hpp"
#include "server/haptics/haptic_channels.hpp"
#include "server/haptics/haptic_loop.hpp"
#include "server/haptics/haptic_thread.hpp"
#include "server/session/catching_room.hpp"
#include "server/session/console_slots.hpp"
#include "server/session/driving_room.hpp"
#include "server/session/session_core.hpp"
#include "server/session/session_provenance.hpp"
#include "server/session/state_sink.hpp"
#include "server/world/site_world.hpp"
#include "server/storage/recorder.hpp"
#include "shared/core/clock.hpp"
#include "shared/core/periodic_timer.hpp"
#include "shared/link/emulated_path.hpp"
#include "shared/protocol/link_key.hpp"
#include "shared/protocol/wire.hpp"

namespace leadtime::server {

struct SessionInfo {
  std::int64_t id = 0;
  std::string name;
  Endpoint agent;
  std::string created_at;
  std::string join_token;  // operates the session (docs/access.md); never listed
};

// The haptic bridge attached to a session, as its hello described it.
struct BridgeInfo {
  std::string device;  // backend: sim, joystick, spacenav, …
  std::string name;    // the device model
  double force_limit_n = 0.0;
  double rate_hz = 0.0;
  std::string connected_at;
};

// Who operates the session now: operator consoles (with the join token, or in
// an open practice room) and an attached haptic bridge, and whether the
// operator said "ready" since the first of them came (docs/sessions.md).
struct OperatorPresence {
  std::size_t connected = 0;
  bool ready = false;
};

class Session : public std::enable_shared_from_this<Session> {
 public:
  static constexpr double tick_rate_hz = 1000.0;

  // `config` is copied: a session keeps its own τv and link settings (a
  // study's protocol may set them, SessionRegistry::create). `world` (may be
  // null: no map) must outlive the session.
  Session(boost::asio::io_context& ioc, SessionInfo info, const ServerConfig& config, const Clock& clock,
                 const wire::LinkKey& key, storage::Recorder& recorder, const SiteWorld* world);
  ~Session();

  void start();
  void stop();

  [[nodiscard]] Admission apply_input(const OperatorInput& input);
  [[nodiscard]] Admission apply_arm_target(const ArmTargetInput& input);
  // A console's client_info: its stereo mode goes into the provenance.
  [[nodiscard]] Admission apply_client_info(const ClientInfo& info);
  // The provenance row as it stands now, for whoever writes the first one.
  [[nodiscard]] storage::ProvenanceRecord provenance_row() const { return provenance_.row(clock_.now()); }
  // A catching room's next throw (POST /api/sessions/{id}/throws).
  [[nodiscard]] ThrowAdmission request_throw();
  // A console joins, in a slot of its role (console_slots.hpp); `address`: the client's.
  [[nodiscard]] Admission add_sink(const std::shared_ptr<StateSink>& sink, ConsoleRole role,
                                   const std::string& address);
  // A console was closed for not reading its frames.
  void count_slow_console() noexcept { consoles_.count_slow_close(); }

  // One bridge at a time drives the session's handle; its haptics thread runs while one is attached.
  [[nodiscard]] Admission attach_bridge(const BridgeInfo& bridge);
  void detach_bridge();
  // From the attached bridge's socket (io thread): the newest device sample.
  void on_device_frame(const bridge_wire::DeviceFrame& frame);
  // For the attached bridge's socket (io thread): the newest handle state.
  [[nodiscard]] const bridge_wire::HandleFrame& latest_handle() { return channels_->handle.latest(); }
  [[nodiscard]] std::chrono::nanoseconds now() const noexcept { return clock_.now(); }

  [[nodiscard]] const SessionInfo& info() const noexcept { return info_; }
  // What the session runs with: the server's configuration with its own τv and link emulation.
  [[nodiscard]] const ServerConfig& config() const noexcept { return config_; }
  // The operator's presence; readiness is lost when the last operator leaves.
  [[nodiscard]] OperatorPresence operator_presence();
  // The operator's "ready" (a console's ready frame, the experimenter's go);
  // refused while nobody operates the session.
  [[nodiscard]] Admission mark_operator_ready();
  // A new join token; the old one is revoked: its operator consoles are
  // closed now, an attached bridge at its next frame (join_generation).
  const std::string& reissue_join_token();
  [[nodiscard]] std::uint64_t join_generation() const noexcept { return join_generation_; }
  // What the agent says is simulated (null parts: not reported yet).
  [[nodiscard]] const SimulatedParts& simulated() const noexcept { return core_.simulated(); }
  // A room with an arm: the session catches instead of driving.
  [[nodiscard]] bool catching() const noexcept { return core_.catching(); }
  // The room (null: the server runs without a map).
  [[nodiscard]] const SiteWorld* world() const noexcept { return world_; }

  // For a study's trial runner (io thread). What the catching site reports:
  struct CatchingStatus {
    bool at_home = false;  // the measured arm at its home pose
    std::uint32_t throws_fired = 0;
    std::optional<ThrowOutcome> last_throw;
    AssistanceView assistance;  // the operator-intent stage: the prediction, a detected attempt
  };
  [[nodiscard]] std::optional<CatchingStatus> catching_status() const;
  // Without an operator target: automatic catching (true, the default) or hold.
  void set_automatic_when_idle(bool automatic);
  // Which system transforms the operator's arm targets (assistance.hpp).
  void set_assist_system(AssistSystem system);
  // A study's instruction: informed subjects see the takeover (the can coloured).
  void set_informed(bool informed);
  // For a driving study's course runner (io thread): the poses the site
  // reported since the last take (DrivingRoom::keep_poses), and the
  // obstacle force on or off.
  void keep_poses(bool on);
  [[nodiscard]] std::vector<ReportedPose> take_poses();
  void set_obstacle_forces(bool on) noexcept { channels_->obstacle_forces.store(on, std::memory_order_relaxed); }
  [[nodiscard]] bool obstacle_forces() const noexcept { return channels_->obstacle_forces.load(std::memory_order_relaxed); }
  // The trial row every state frame carries (docs/console-frames.md `state.trial`); null: none.
  void set_trial_view(nlohmann::json trial) { trial_view_ = std::move(trial); }
  // Live part of the session object of the API: link, robot, command.
  [[nodiscard]] nlohmann::json live_json();

 private:
  void do_receive();
  void on_receive(const boost::system::error_code& ec, std::size_t bytes);
  void on_tick();
  void flush_outbox();
  void transmit(std::span<const std::byte> bytes);
  void send_frame();

  [[nodiscard]] nlohmann::json haptics_json();
  [[nodiscard]] nlohmann::json consoles_json();

  // The operator's readiness goes when the last operator does.
  void forget_ready_if_alone();

  SessionInfo info_;
  const ServerConfig config_;
  const Clock& clock_;
  const SiteWorld* world_;
  // Aligned to cache lines, hence on the heap; shared by the threads below.
  std::unique_ptr<haptics::HapticChannels> channels_ = std::make_unique<haptics::HapticChannels>();
  SessionCore core_;
  SessionProvenance provenance_;
  haptics::HapticLoop haptic_loop_;
  haptics::HapticThread haptic_thread_;
  haptics::LoopStatistics loop_stats_;
  std::optional<BridgeInfo> bridge_;
  std::uint64_t bridges_attached_ = 0;
  std::uint64_t device_frames_ = 0;
  link::EmulatedPath to_agent_;    // what is sent, emulated when configured
  link::EmulatedPath from_agent_;  // what is received, likewise

  boost::asio::ip::udp::socket socket_;
  PeriodicTimer tick_timer_;
  PeriodicTimer stream_timer_;
  std::array<std::byte, wire::max_datagram_size + 1> rx_{};  // +1 detects oversize
  bool running_ = false;
  std::uint64_t send_failures_ = 0;
  std::uint64_t agent_unreachable_ = 0;  // ICMP port unreachable seen
  std::uint64_t frame_sequence_ = 0;
  ConsoleSlots consoles_;
  nlohmann::json trial_view_;  // null until a study runs here
  bool operator_ready_ = false;
  std::uint64_t operator_ready_count_ = 0;  // "ready"s taken
  std::uint64_t join_generation_ = 0;       // join tokens re-issued
};

// The session's state as the API and the stream show it.
[[nodiscard]] nlohmann::json snapshot_json(const SessionSnapshot& s, const wire::ReceiveCounters& refused,
                                           std::uint64_t send_failures, std::uint64_t agent_unreachable);

}  // namespace leadtime::server
