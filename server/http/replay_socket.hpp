#pragma once

// The replay WebSocket, /ws/replay/trials/{id} or /ws/replay/sessions/{id}
// (docs/console-frames.md, "Replay"): the world's scene, then the recorded
// stretch as state frames at 60 Hz of replay time scaled by the speed
// (0.1×–4×), paused at 0 s until told to play. The console steers it with
//   {"type": "replay", "speed": S, "paused": B, "seek_s": T}   (each optional)
// and every frame carries `replay` {position_s, duration_s, speed, paused,
// at_ns}; a trial's stretch starts half a second before its "go" and ends
// half a second after its outcome (trial_from_s, trial_to_s say where).
// Read-only: anyone may watch a replay.

#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/steady_timer.hpp>
#include <chrono>
#include <memory>
#include <string>

#include "server/experiments/replay.hpp"
#include "server/http/frame_socket.hpp"

namespace leadtime::server {

// The replay's clock: where it is, how fast it goes, paused or not.
struct ReplayClock {
  static constexpr double min_speed = 0.1;
  static constexpr double max_speed = 4.0;
  double position_s = 0.0;
  double speed = 1.0;
  bool paused = false;
  // Advances by `wall_s` of real time, stopping (paused) at `duration_s`.
  void advance(double wall_s, double duration_s) noexcept;
};

// Applies one control message to `clock`; the error naming the field, or
// empty when it was taken (nothing changes on an error).
[[nodiscard]] std::string apply_replay_control(std::string_view text, double duration_s, ReplayClock& clock);

class ReplaySocket : public FrameSocket {
 public:
  static constexpr std::size_t queue_limit = 8;  // frames held (at most one state frame waits)
  static constexpr std::size_t message_limit = 4 * 1024;
  static constexpr std::chrono::milliseconds frame_period{16};

  ReplaySocket(boost::asio::ip::tcp::socket&& socket, experiments::Replay replay,
               std::shared_ptr<const std::string> scene, nlohmann::json about);

 private:
  void on_open() override;
  void on_message(std::string_view bytes, bool text) override;
  void on_gone() override { timer_.cancel(); }
  void tick();

  boost::asio::steady_timer timer_;
  experiments::Replay replay_;
  std::shared_ptr<const std::string> scene_;
  nlohmann::json about_;  // what is replayed: trial_id, session_id
  // Opens paused at 0 s: the viewer presses play, so nothing has played before the page is up.
  ReplayClock clock_{.position_s = 0.0, .speed = 1.0, .paused = true};
  std::chrono::steady_clock::time_point last_tick_;
  std::uint64_t seq_ = 0;
};

}  // namespace leadtime::server
