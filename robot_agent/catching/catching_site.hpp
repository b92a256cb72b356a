#pragma once

// The SIMULATED catching site (thesis ch. 4; docs/catching.md): the launcher
// throws a ball that truly flies (eq. 2.13, with the launcher's scatter); two
// simulated cameras render it into real 320×240 frames at 50 Hz; the stereo
// tracker finds and triangulates it and tells when a throw is in flight; the
// ball EKF refines it; the arm controller moves the arm — to the operator's
// target, home, or, under automatic control, to the catch point re-chosen on
// every estimate; the judge decides caught or missed. Arm commands are held
// until their execution time, as the robot's drive commands are.
//
// No sockets or timers: the agent core (or a test, or bench_catching) hands
// it the time; each camera frame ends in one report to the observer.

#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <vector>

#include "robot_agent/catching/catch_judge.hpp"
#include "robot_agent/catching/launcher.hpp"
#include "robot_agent/catching/recorded_balls.hpp"
#include "robot_agent/vision/sim_stereo_rig.hpp"
#include "robot_agent/vision/stereo_ball_tracker.hpp"
#include "shared/models/arm_controller.hpp"
#include "shared/models/ball_filter.hpp"

namespace leadtime::agent {

struct CatchingSiteParams {
  models::ArmPlacement placement;
  models::ArmControllerParams controller;
  LauncherParams launcher;
  std::vector<LauncherSetting> pattern;  // one setting per throw, cycled; at least one
  // Recorded ball measurements (thesis Experiment 1): when given, each throw
  // plays the next recording, cycled, instead of the launcher and cameras —
  // its points reach the filter as their time comes, as live ones would,
  // and the judge takes the recorded path (straight between points) as the
  // ball's.
  std::vector<RecordedThrow> recorded;
  std::uint64_t seed = 1;                // launcher scatter and camera noise

  vision::StereoCalibration calibration;
  vision::SimScene scene;
  vision::SimCameraParams camera;
  vision::VisionParams vision;
  // How well the ball's centre is found in each image [px], for the
  // triangulated point's covariance.
  double pixel_sigma = 0.3;
  models::BallFilterParams filter;

  std::chrono::nanoseconds step{std::chrono::milliseconds(1)};
  std::chrono::nanoseconds frame_period{std::chrono::milliseconds(20)};
  // A new ball sits in the launcher this long after a throw ends.
  std::chrono::nanoseconds reload{std::chrono::milliseconds(600)};
  std::chrono::nanoseconds throw_timeout{std::chrono::seconds(3)};
  double ball_radius_m = 0.035;
  // Below this the ball is on the floor; behind this x it hit the back wall.
  double floor_z_m = 0.0;
  double back_wall_x_m = -1.9;
};

// The simulated site of a catching room's map: its arm placement, the
// launcher's pattern file, the cameras' calibration file (with the map's
// room and the catching room's distractors in view). Throws leadtime::Error
// naming the file and line of a bad pattern or calibration, or a map
// without an arm.
[[nodiscard]] CatchingSiteParams simulated_catching_site(const world::WorldMap& map,
                                                         const std::filesystem::path& pattern_file,
                                                         const std::filesystem::path& calibration_file,
                                                         std::uint64_t seed);

// Throws leadtime::Error naming the field: no pattern, a non-positive step,
// frame period or radius, a frame period that is not a whole number of steps.
void validate(const CatchingSiteParams& params);

// One finished throw.
struct ThrowRecord {
  std::uint32_t number = 0;
  LauncherSetting setting;
  std::chrono::nanoseconds launched_at{0};
  std::chrono::nanoseconds ended_at{0};
  ThrowOutcome outcome = ThrowOutcome::in_flight;
  double closest_m = 0.0;
  // Where and when the ball truly crossed the catching window's plane (the
  // can's opening at the home pose), in the room frame; not set if it never did.
  std::optional<Eigen::Vector3d> crossing_m;
  std::chrono::nanoseconds crossing_time{0};
};

// What the site reports after each camera frame.
struct SiteFrame {
  std::chrono::nanoseconds time{0};
  vision::BallObservation seen;
  std::chrono::nanoseconds vision_duration{0};  // wall time the tracker took on the pair
  models::BallEstimate estimate;  // the EKF, as of this frame
  bool ball_in_flight = false;    // as the vision sees it
  std::uint32_t throw_number = 0;  // the throw being tracked (or the last)
  models::JointState arm;
  bool assisted = false;
  std::uint64_t last_command_sequence = 0;
  std::uint32_t throws_fired = 0;
  std::optional<ThrowRecord> last_throw;
};

class CatchingSiteObserver {
 public:
  virtual ~CatchingSiteObserver() = default;
  virtual void on_frame(const SiteFrame& frame) = 0;
  virtual void on_throw_end(const ThrowRecord&) {}
};

struct CatchingSiteCounters {
  std::uint64_t frames = 0;
  std::uint64_t seen = 0;
  std::uint64_t filter_updates = 0;
  std::uint64_t filter_outliers = 0;
  std::uint64_t filter_refused = 0;
  std::uint64_t arm_commands = 0;
  std::uint64_t arm_commands_stale = 0;  // older than one already taken
  std::uint64_t arm_commands_dropped = 0;  // the queue was full
  std::uint64_t throw_requests_ignored = 0;  // not the next throw
  std::uint64_t caught = 0;
  std::uint64_t missed = 0;
};

class CatchingSite {
 public:
  static constexpr std::size_t command_queue_limit = 64;  // 1.3 s of commands at 50 Hz

  // Validates the parameters and builds the cameras (throws leadtime::Error).
  CatchingSite(CatchingSiteParams params, std::chrono::nanoseconds start);

  // An arm command to take at `exec_time` (held until then).
  void schedule_command(std::chrono::nanoseconds exec_time, std::uint64_t sequence, models::ArmControl control,
                        const Eigen::Vector3d& base_target_room_m) noexcept;
  // Fire throw `number` as soon as a ball is loaded: only the throw after the
  // last one fired is taken (a repeated request is harmless).
  void request_throw(std::uint32_t number) noexcept;
  // A new session: forget commands and requests, numbering throws afresh; a
  // throw still flying is abandoned without an outcome.
  void restart_numbering() noexcept;

  // The clock was stepped: carry on from `now` without simulating the gap.
  void skip_to(std::chrono::nanoseconds now) noexcept;
  [[nodiscard]] std::chrono::nanoseconds next_step() const noexcept { return next_step_; }

  // Runs the site up to `now` in steps; each frame reports to `observer`.
  void advance(std::chrono::nanoseconds now, CatchingSiteObserver& observer);

  [[nodiscard]] const models::ArmController& arm() const noexcept { return controller_; }
  [[nodiscard]] const models::BallFilter& filter() const noexcept { return filter_; }
  [[nodiscard]] const vision::StereoBallTracker& tracker() const noexcept { return tracker_; }
  [[nodiscard]] const CatchingSiteCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] std::uint32_t throws_fired() const noexcept { return throws_fired_; }
  [[nodiscard]] bool ball_flying() const noexcept { return ball_ == BallPhase::flying; }
  // The true ball (SIMULATION ONLY), when it is in the launcher or flying.
  [[nodiscard]] std::optional<Eigen::Vector3d> true_ball() const noexcept;
  [[nodiscard]] const CatchingSiteParams& params() const noexcept { return params_; }

 private:
  enum class BallPhase : std::uint8_t { loaded, flying, gone };
  struct QueuedCommand {
    std::chrono::nanoseconds exec_time{0};
    std::uint64_t sequence = 0;
    models::ArmControl control = models::ArmControl::home;
    Eigen::Vector3d target = Eigen::Vector3d::Zero();
  };

  void take_due_commands(std::chrono::nanoseconds t) noexcept;
  void fire(std::chrono::nanoseconds t);
  void fly(std::chrono::nanoseconds t, CatchingSiteObserver& observer);
  void end_throw(std::chrono::nanoseconds t, ThrowOutcome outcome, CatchingSiteObserver& observer);
  void camera_frame(std::chrono::nanoseconds t, CatchingSiteObserver& observer);
  // Recorded throws: the path's position `elapsed_s` into the recording.
  [[nodiscard]] Eigen::Vector3d recorded_position(double elapsed_s) const noexcept;
  [[nodiscard]] vision::BallObservation play_recorded(std::chrono::nanoseconds t);
  void update_filter(std::chrono::nanoseconds time, const Eigen::Vector3d& p);
  void track(const vision::BallObservation& seen);
  [[nodiscard]] std::optional<Eigen::Vector3d> ball_at(std::chrono::nanoseconds t) const;

  CatchingSiteParams params_;
  Launcher launcher_;
  std::shared_ptr<const vision::SimStereoRig> rig_;
  vision::StereoBallTracker tracker_;
  models::BallFilter filter_;
  models::ArmController controller_;
  CatchJudge judge_;
  double window_plane_x_m_ = 0.0;  // base frame

  std::chrono::nanoseconds next_step_;
  std::chrono::nanoseconds next_frame_;
  std::uint64_t frame_index_ = 0;

  std::array<QueuedCommand, command_queue_limit> queue_{};
  std::size_t queue_size_ = 0;
  std::uint64_t last_sequence_ = 0;     // newest scheduled
  std::uint64_t applied_sequence_ = 0;  // newest taken
  bool any_command_ = false;

  BallPhase ball_ = BallPhase::loaded;
  models::BallState truth_;
  std::chrono::nanoseconds truth_time_{0};
  std::chrono::nanoseconds reload_at_{0};
  std::uint32_t throws_fired_ = 0;
  std::uint32_t requested_ = 0;
  std::size_t next_setting_ = 0;
  ThrowRecord current_;
  std::optional<ThrowRecord> last_throw_;
  std::uint32_t tracked_throw_ = 0;
  const RecordedThrow* recording_ = nullptr;  // the throw being played
  std::optional<RecordedThrowPlayer> player_;

  CatchingSiteCounters counters_;
};

}  // namespace leadtime::agent
