#pragma once

// The room a session runs in, as the map says (shared/world/world_map.hpp):
// a driving room (server/session/driving_room.hpp: drive commands, the Smith
// predictor, odometry and laser fixes) or a catching room
// (catching_room.hpp: arm commands, throws, ball estimates, the arm's
// predictor). The session core (session_core.hpp) gives its room the
// operator's inputs, the haptic handle's commands and every authentic report
// from the agent; the room sends its commands through the link
// (agent_link.hpp). Each room steps its own predictor on the link's thread
// (docs/architecture.md, "Where predictors run").

#include <chrono>
#include <cstdint>
#include <string>

#include "server/haptics/haptic_channels.hpp"
#include "server/session/catching_snapshot.hpp"
#include "server/session/session_snapshot.hpp"
#include "shared/core/result.hpp"
#include "shared/models/diff_drive.hpp"
#include "shared/protocol/wire.hpp"

namespace leadtime::server {

class AgentLink;

// One operator drive input, already validated at the WebSocket boundary.
struct OperatorInput {
  std::int64_t sequence = 0;
  double client_time_ms = 0.0;
  drive::Command command;
  std::string source;
};

// Why a session refused something (each caller maps it onto its protocol).
enum class Refused : std::uint8_t {
  session_ended,
  wrong_room,   // a drive input in a catching room, an arm target or a throw in a driving room
  busy,         // another bridge drives the session
  too_many,     // consoles
  no_operator,  // "ready" with nobody operating the session
};

using Admission = Result<Refused>;
using ThrowAdmission = Result<Refused, std::uint32_t>;  // the throw's number

enum class RoomKind : std::uint8_t { driving, catching };

class Room {
 public:
  virtual ~Room() = default;

  [[nodiscard]] virtual RoomKind kind() const noexcept = 0;

  [[nodiscard]] virtual Admission on_drive_input(std::chrono::nanoseconds now, const OperatorInput& input) = 0;
  [[nodiscard]] virtual Admission on_arm_target(std::chrono::nanoseconds now, const ArmTargetInput& input) = 0;
  // The haptic loop's newest handle command.
  virtual void on_handle(std::chrono::nanoseconds now, const haptics::HandleCommand& handle) = 0;
  [[nodiscard]] virtual ThrowAdmission request_throw(std::chrono::nanoseconds now) = 0;

  // An authentic report from the agent (time replies are the link's).
  virtual void on_report(std::chrono::nanoseconds now, const wire::Datagram& d, const AgentLink& link) = 0;
  // The agent starts the session afresh (it restarted, or served another
  // session in between; the handshake says so): its measurements begin a
  // new frame and its throws count from one again.
  virtual void on_agent_restart(std::chrono::nanoseconds now) = 0;

  // Every tick: steps the predictor, sends what is due through `link`.
  virtual void advance(std::chrono::nanoseconds now, AgentLink& link) = 0;
  // The session's last command (a stop; the arm home).
  virtual void stop(std::chrono::nanoseconds now, AgentLink& link) = 0;

  // The room's part of the snapshot, after the link's.
  virtual void fill(std::chrono::nanoseconds now, SessionSnapshot& s) const = 0;
};

}  // namespace leadtime::server
