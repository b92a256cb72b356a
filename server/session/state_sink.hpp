#pragma once

// What receives a session's frames (a console's WebSocket,
// server/http/websocket_session.hpp). A state frame is state: a newer one
// makes an unsent older one worthless. Other frames (the scene, errors) must
// all arrive.

#include <cstdint>
#include <memory>
#include <string>

namespace leadtime::server {

enum class FrameKind : std::uint8_t { state, message };

class StateSink {
 public:
  virtual ~StateSink() = default;
  virtual void send_frame(std::shared_ptr<const std::string> frame, FrameKind kind) = 0;
  virtual void session_ended() = 0;
  // Its way in is no longer valid (the join link was re-issued): closed, saying `why`.
  virtual void access_revoked(const std::string& why) = 0;
};

}  // namespace leadtime::server
