#pragma once

// Everything one session does, without sockets or timers: the link to its
// agent (agent_link.hpp) and the room it runs in (room.hpp: driving_room.hpp
// or catching_room.hpp), joined on one clock. Operator inputs and the agent's
// datagrams in; commands and clock-sync requests out through the outbox; the
// haptic loop's handle commands in, its samples to the recorder.
// leadtime-server runs it behind UDP (session.hpp); tests and the benchmarks
// run it, and the haptic loop, on a virtual clock against an AgentCore.

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>

#include "server/config/server_config.hpp"
#include "server/haptics/haptic_channels.hpp"
#include "server/session/agent_link.hpp"
#include "server/session/room.hpp"
#include "server/session/session_snapshot.hpp"
#include "server/storage/recorder.hpp"
#include "shared/models/arm_kinematics.hpp"
#include "shared/protocol/link_key.hpp"

namespace leadtime::server {

// What the agent's datagrams say is a simulation (wire.hpp's *_simulated
// flags), each unknown until a datagram of its kind has come.
struct SimulatedParts {
  std::optional<bool> odometry;  // the mobile robot
  std::optional<bool> arm;
  std::optional<bool> ball;  // the ball and its cameras
  // The robot (the mobile robot or the arm) is a simulation when either says
  // so; unknown while neither has reported.
  [[nodiscard]] std::optional<bool> robot() const noexcept {
    if (!odometry && !arm) return std::nullopt;
    return odometry.value_or(false) || arm.value_or(false);
  }
};

class SessionCore {
 public:
  // With `arm`, a catching room (throws leadtime::Error for an arm it cannot model); else a driving room.
  SessionCore(std::uint32_t session_id, const ServerConfig& config, const wire::LinkKey& key,
              storage::RecordSink& records, haptics::HapticChannels& haptics, std::chrono::nanoseconds start,
              const std::optional<models::ArmPlacement>& arm = std::nullopt);
  ~SessionCore();

  [[nodiscard]] Admission on_input(std::chrono::nanoseconds now, const OperatorInput& input);
  [[nodiscard]] Admission on_arm_target(std::chrono::nanoseconds now, const ArmTargetInput& input);
  [[nodiscard]] ThrowAdmission request_throw(std::chrono::nanoseconds now);
  void on_datagram(std::chrono::nanoseconds now, std::span<const std::byte> bytes);
  // Takes the handle's command, records the haptic samples, runs the link and
  // the room (its predictor, its commands).
  void advance(std::chrono::nanoseconds now);
  // One last command (a stop, the arm home), then nothing more is sent.
  void stop(std::chrono::nanoseconds now);
  [[nodiscard]] bool stopped() const noexcept { return stopped_; }
  // Something that happened to the session, for its record.
  void record_event(std::chrono::nanoseconds now, const std::string& kind, const std::string& detail);

  template <typename F>
  void drain(F&& f) {
    link_.drain(std::forward<F>(f));
  }

  [[nodiscard]] SessionSnapshot snapshot(std::chrono::nanoseconds now) const;
  [[nodiscard]] const wire::ReceiveCounters& receive_counters() const noexcept { return link_.receive_counters(); }
  [[nodiscard]] std::chrono::nanoseconds virtual_delay() const noexcept { return link_.virtual_delay(); }
  [[nodiscard]] const link::ClockSync& clock_sync() const noexcept { return link_.clock(); }

  [[nodiscard]] const SimulatedParts& simulated() const noexcept { return simulated_; }
  [[nodiscard]] RoomKind room_kind() const noexcept { return room_->kind(); }
  [[nodiscard]] bool catching() const noexcept { return room_->kind() == RoomKind::catching; }
  // The room as the kind a caller needs (a study's runner): null when it is the other kind.
  template <typename R>
  [[nodiscard]] R* room_as() noexcept {
    return dynamic_cast<R*>(room_.get());
  }
  template <typename R>
  [[nodiscard]] const R* room_as() const noexcept {
    return dynamic_cast<const R*>(room_.get());
  }

 private:
  void record_haptic_samples();

  std::uint32_t session_id_;
  storage::RecordSink& records_;
  haptics::HapticChannels& haptics_;
  AgentLink link_;
  std::unique_ptr<Room> room_;
  SimulatedParts simulated_;
  bool stopped_ = false;
};

}  // namespace leadtime::server
