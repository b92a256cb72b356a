#pragma once

// Everything one driving session's link does, without sockets or timers:
// operator input and datagrams in, commands and clock-sync requests out. The
// Smith predictor itself runs in the session's haptic loop: this core feeds it
// (commands sent, measurements, τv) and reads its prediction back through the
// lock-free channels, and takes the handle's command when a device drives.
// leadtime-server runs it behind UDP; tests and the prediction benchmark run
// it, and the haptic loop, on a virtual clock against an AgentCore.
//
// In a room with an arm (a catching room) the session sends no drive
// commands: its CatchingLink commands the arm and asks for throws, and takes
// the ball estimates and arm states; clock sync and τv are the same.

#include <array>
#include <chrono>
#include <memory>
#include <cstddef>
#include <cstdint>
#include <vector>
#include <optional>
#include <span>
#include <string>

#include "server/config/server_config.hpp"
#include "server/haptics/haptic_channels.hpp"
#include "server/predict/smith_predictor.hpp"
#include "server/session/catching_link.hpp"
#include "server/storage/recorder.hpp"
#include "shared/link/clock_sync.hpp"
#include "shared/models/diff_drive.hpp"
#include "shared/protocol/link_key.hpp"
#include "shared/protocol/outbox.hpp"
#include "shared/protocol/secure_link.hpp"
#include "shared/protocol/wire.hpp"

namespace leadtime::server {

// One operator input, already validated at the WebSocket boundary.
struct OperatorInput {
  std::int64_t sequence = 0;
  double client_time_ms = 0.0;
  drive::Command command;
  std::string source;
};

// What became of an operator input.
enum class InputVerdict : std::uint8_t {
  taken,
  session_ended,
  wrong_room,  // a drive input in a catching room, or an arm target in a driving room
};

struct LinkStats {
  std::uint64_t commands_sent = 0;
  std::uint64_t time_requests_sent = 0;
  std::uint64_t datagrams_received = 0;   // authentic ones
  std::uint64_t odometry_received = 0;
  std::uint64_t localizations_received = 0;
  std::uint64_t out_of_order = 0;         // arrived after a newer one
  std::uint64_t agent_restarts = 0;
  std::uint64_t lost_estimate = 0;        // sequence numbers never seen
  double loss_rate = 0.0;
  double reorder_rate = 0.0;
  double late_command_rate = 0.0;         // as the agent counts them
  bool watchdog_stop = false;             // the agent says it is braking for want of commands
  link::RoundTripStats round_trip;
  bool clock_synced = false;
  std::chrono::nanoseconds clock_offset{0};
};

struct SessionSnapshot {
  std::chrono::nanoseconds now{0};
  bool link_up = false;
  std::string link_down_reason;
  std::chrono::nanoseconds last_datagram_at{0};
  predict::Prediction prediction;       // robot τv ahead
  wire::Odometry measured;              // newest odometry as received (delayed)
  bool has_ground_truth = false;
  wire::GroundTruth ground_truth;       // SIMULATION ONLY
  double prediction_rms_error_m = 0.0;  // predicted vs true pose, when truth is known
  std::uint64_t prediction_error_samples = 0;
  drive::Command command;               // last sent
  bool input_live = false;
  std::chrono::nanoseconds last_input_at{0};
  std::string input_source;
  std::chrono::nanoseconds virtual_delay{0};
  bool adaptive_virtual_delay = false;
  std::chrono::nanoseconds virtual_delay_target{0};  // what adaptive τv is moving toward
  std::chrono::nanoseconds one_way_p99{0};            // server → agent, from clock sync
  LinkStats link;
  std::optional<CatchingSnapshot> catching;  // a catching room's session only
};

// A pose the robot site reported (driving): its ground truth when it is a
// simulation that sends one, else its odometry.
struct ReportedPose {
  std::chrono::nanoseconds measured_at{0};  // the site's clock
  double x_m = 0.0;
  double y_m = 0.0;
  double heading_rad = 0.0;
  double speed_mps = 0.0;
  bool ground_truth = false;
  std::uint32_t collisions = 0;  // ground truth: the site's count
};

class SessionCore {
 public:
  static constexpr std::size_t pose_log_limit = 2048;  // 100 s of poses at 20 Hz

  static constexpr std::size_t prediction_log_limit = 1024;  // 10 s of predictions every 10 ms

  // With `arm`, a catching session (throws leadtime::Error for an arm it cannot model).
  SessionCore(std::uint32_t session_id, const ServerConfig& config, const wire::LinkKey& key,
              storage::RecordSink& records, haptics::HapticChannels& haptics, std::chrono::nanoseconds start,
              const std::optional<models::ArmPlacement>& arm = std::nullopt);

  InputVerdict on_input(std::chrono::nanoseconds now, const OperatorInput& input);
  [[nodiscard]] InputVerdict on_arm_target(std::chrono::nanoseconds now, const ArmTargetInput& input);
  // The number of the throw asked for; nullopt in a driving room or once stopped.
  [[nodiscard]] std::optional<std::uint32_t> request_throw(std::chrono::nanoseconds now);
  [[nodiscard]] bool catching() const noexcept { return catching_ != nullptr; }
  // The catching link, in a catching room (null otherwise).
  [[nodiscard]] CatchingLink* catching_link() noexcept { return catching_.get(); }
  [[nodiscard]] const CatchingLink* catching_link() const noexcept { return catching_.get(); }
  void on_datagram(std::chrono::nanoseconds now, std::span<const std::byte> bytes);
  // Runs the predictor, and sends commands and time requests when due.
  void advance(std::chrono::nanoseconds now);
  // One last stop command, then nothing more is sent.
  void stop(std::chrono::nanoseconds now);
  // Something that happened to the session, for its record.
  void record_event(std::chrono::nanoseconds now, const std::string& kind, const std::string& detail);

  template <typename F>
  void drain(F&& f) {
    outbox_.drain(std::forward<F>(f));
  }

  [[nodiscard]] SessionSnapshot snapshot(std::chrono::nanoseconds now) const;
  [[nodiscard]] const wire::ReceiveCounters& receive_counters() const noexcept { return receiver_.counters(); }
  // The newest prediction from the haptic loop, as of the last advance().
  [[nodiscard]] const predict::Prediction& prediction() const noexcept { return prediction_; }
  [[nodiscard]] std::chrono::nanoseconds virtual_delay() const noexcept { return virtual_delay_; }
  // Predictor events the haptic loop had no room for (it is stalled).
  [[nodiscard]] std::uint64_t predictor_events_dropped() const noexcept { return events_dropped_; }
  [[nodiscard]] const link::ClockSync& clock_sync() const noexcept { return sync_; }
  // Keep every pose the site reports (a driving-course run follows them),
  // ground truth once any has come, odometry before; at most pose_log_limit
  // between takes (the oldest go). Off: none kept, and the kept ones dropped.
  void keep_poses(bool on);
  [[nodiscard]] std::vector<ReportedPose> take_poses();

 private:
  struct LoggedPrediction {
    std::chrono::nanoseconds time{0};
    predict::Pose2 pose;
  };

  void send(std::chrono::nanoseconds now, const wire::Payload& payload);
  void to_predictor(const haptics::PredictorEvent& e) noexcept;
  void set_virtual_delay(std::chrono::nanoseconds virtual_delay) noexcept;
  void take_handle_command(std::chrono::nanoseconds now);
  void record_haptic_samples();
  void send_command(std::chrono::nanoseconds now);
  void send_catching(std::chrono::nanoseconds now, bool commanding);
  void handle_odometry(std::chrono::nanoseconds now, const wire::Header& h, const wire::Odometry& o);
  void handle_ground_truth(std::chrono::nanoseconds now, const wire::GroundTruth& g);
  [[nodiscard]] drive::Command current_command(std::chrono::nanoseconds now) const noexcept;
  void adapt_virtual_delay();
  void slew_virtual_delay(std::chrono::nanoseconds now);

  std::uint32_t session_id_;
  const ServerConfig& config_;
  storage::RecordSink& records_;
  wire::SecureReceiver receiver_;
  wire::Outbox outbox_;
  link::ClockSync sync_;
  haptics::HapticChannels& haptics_;
  std::unique_ptr<CatchingLink> catching_;  // a catching room only
  predict::Prediction prediction_;
  std::chrono::nanoseconds virtual_delay_;
  std::uint64_t events_dropped_ = 0;
  bool stopped_ = false;

  std::chrono::nanoseconds next_command_;
  std::chrono::nanoseconds next_time_request_;
  std::chrono::nanoseconds next_prediction_log_;


  // One-way delays server → agent, as clock sync measures them.
  static constexpr std::size_t one_way_window = 128;
  std::array<std::chrono::nanoseconds, one_way_window> one_way_{};
  std::size_t one_way_next_ = 0;
  std::size_t one_way_size_ = 0;
  std::chrono::nanoseconds one_way_p99_{0};
  std::chrono::nanoseconds virtual_delay_target_{0};
  std::chrono::nanoseconds last_adapted_{0};
  bool virtual_delay_settled_ = false;

  std::uint64_t command_sequence_ = 0;
  std::array<wire::CommandEntry, wire::DriveCommand::repeated> recent_commands_{};  // newest first
  std::size_t recent_count_ = 0;

  OperatorInput input_;
  std::chrono::nanoseconds last_input_at_{std::chrono::nanoseconds::min() / 2};
  bool input_timed_out_ = true;
  std::chrono::nanoseconds haptic_live_until_{std::chrono::nanoseconds::min()};  // console input ignored until then
  drive::Command last_command_;

  // What came back.
  bool link_up_ = false;
  std::chrono::nanoseconds last_datagram_at_{0};
  bool any_datagram_ = false;
  std::uint64_t first_in_sequence_ = 0;
  std::uint64_t newest_in_sequence_ = 0;
  std::uint64_t received_since_first_ = 0;
  std::uint64_t newest_odometry_sequence_ = 0;
  wire::Odometry measured_;
  bool has_truth_ = false;
  wire::GroundTruth truth_;
  LinkStats stats_;
  bool keep_poses_ = false;
  std::vector<ReportedPose> poses_;
  void keep_pose(const ReportedPose& p);

  std::array<LoggedPrediction, prediction_log_limit> predictions_{};
  std::size_t predictions_next_ = 0;
  std::size_t predictions_size_ = 0;
  double error_sum_sq_ = 0.0;
  std::uint64_t error_samples_ = 0;

};

}  // namespace leadtime::server
