#pragma once

// A driving room's side of a session (thesis ch. 3): the operator's input
// (a console's, or the haptic handle's while a device is engaged: see
// input_arbiter.hpp) becomes a drive command every 1/command_rate_hz, sent
// for execution τv from now with the three before it repeated; the Smith
// predictor (server/predict/smith_predictor.hpp) runs the robot's model τv
// ahead on exactly those commands, corrected by the odometry and laser fixes
// as they come, and its prediction goes to the haptic loop through the
// session's channels; where the site reports ground truth (a simulated
// robot) the prediction's error is measured (prediction_monitor.hpp).

#include <array>
#include <chrono>
#include <cstdint>
#include <memory>
#include <vector>

#include "server/config/server_config.hpp"
#include "server/haptics/haptic_channels.hpp"
#include "server/predict/smith_predictor.hpp"
#include "server/session/input_arbiter.hpp"
#include "server/session/pose_log.hpp"
#include "server/session/prediction_monitor.hpp"
#include "server/session/room.hpp"
#include "server/storage/recorder.hpp"

namespace leadtime::server {

class DrivingRoom final : public Room {
 public:
  DrivingRoom(std::uint32_t session_id, const ServerConfig& config, storage::RecordSink& records,
              haptics::HapticChannels& haptics, std::chrono::nanoseconds start);

  [[nodiscard]] RoomKind kind() const noexcept override { return RoomKind::driving; }
  [[nodiscard]] Admission on_drive_input(std::chrono::nanoseconds now, const OperatorInput& input) override;
  [[nodiscard]] Admission on_arm_target(std::chrono::nanoseconds now, const ArmTargetInput& input) override;
  void on_handle(std::chrono::nanoseconds now, const haptics::HandleCommand& handle) override;
  [[nodiscard]] ThrowAdmission request_throw(std::chrono::nanoseconds now) override;
  void on_report(std::chrono::nanoseconds now, const wire::Datagram& d, const AgentLink& link) override;
  void on_agent_restart(std::chrono::nanoseconds now) override;
  void advance(std::chrono::nanoseconds now, AgentLink& link) override;
  void stop(std::chrono::nanoseconds now, AgentLink& link) override;
  void fill(std::chrono::nanoseconds now, SessionSnapshot& s) const override;

  // The newest prediction, as of the last advance.
  [[nodiscard]] const predict::Prediction& prediction() const noexcept { return prediction_; }
  // Keep every pose the site reports (a driving-course run follows them).
  void keep_poses(bool on) { poses_.keep(on); }
  [[nodiscard]] std::vector<ReportedPose> take_poses() { return poses_.take(); }

 private:
  void send_command(std::chrono::nanoseconds now, AgentLink& link, const drive::Command& command);
  void on_odometry(std::chrono::nanoseconds now, const wire::Header& h, const wire::Odometry& o, const AgentLink& link);
  void on_localization(std::chrono::nanoseconds now, const wire::Header& h, const wire::Localization& fix,
                       const AgentLink& link);
  void on_ground_truth(std::chrono::nanoseconds now, const wire::GroundTruth& g, const AgentLink& link);
  void record_event(std::chrono::nanoseconds now, const std::string& kind, const std::string& detail);

  std::uint32_t session_id_;
  const ServerConfig& config_;
  storage::RecordSink& records_;
  haptics::HapticChannels& haptics_;
  // Large (its history): on the heap.
  std::unique_ptr<predict::SmithPredictor> predictor_;
  predict::Prediction prediction_;
  InputArbiter arbiter_;
  drive::Command input_command_;  // the obeyed input's, clamped to the robot's limits
  drive::Command last_command_;   // sent

  std::chrono::nanoseconds next_command_;
  std::uint64_t command_sequence_ = 0;
  std::array<wire::CommandEntry, wire::DriveCommand::repeated> recent_commands_{};  // newest first
  std::size_t recent_count_ = 0;

  std::uint64_t newest_odometry_sequence_ = 0;
  wire::Odometry measured_;
  bool has_truth_ = false;
  wire::GroundTruth truth_;
  LinkStats counters_;  // the room's part: commands, odometry, fixes, the agent's flags
  PredictionMonitor monitor_;
  PoseLog poses_;
};

}  // namespace leadtime::server
