#pragma once

// The modified Smith predictor of thesis §3.1 (Fig. 3.3). The server runs the
// robot's own model τv ahead of real time, fed with exactly the commands sent
// to the robot at their execution times, so the simulated state ysim(t + τv) is
// the robot's state when the command issued now is executed. Each measurement
// (odometry: frequent, relative; laser: rare, absolute, late) is compared with
// the simulation (or the odometry) at its measurement time, and the low-pass
// filtered errors are taken off, with derotation:
//   ycorr = ysim − LP(δo) − LP(δl)
// Fixed-size buffers only: advancing and correcting never allocate.

#include <array>
#include <chrono>
#include <cstddef>
#include <optional>

#include "server/predict/correction_channel.hpp"
#include "shared/core/ring_buffer.hpp"
#include "shared/models/diff_drive.hpp"

namespace leadtime::predict {

struct PredictorParams {
  drive::Params robot;
  std::chrono::nanoseconds step{std::chrono::milliseconds(1)};  // simulation step
  std::chrono::duration<double> odometry_time_constant{0.10};
  std::chrono::duration<double> laser_time_constant{0.50};
};

// The corrected prediction for one instant.
struct Prediction {
  std::chrono::nanoseconds time{};  // the instant predicted (server clock): now + τv
  drive::State simulated;            // ysim
  drive::State corrected;            // ycorr: pose corrected, velocities as simulated
  CorrectionChannel laser;           // the laser channel's correction at that instant

  // An odometry-frame pose placed in the world with the laser correction.
  [[nodiscard]] Pose2 odometry_to_world(const Pose2& odometry_pose) const noexcept { return laser.apply(odometry_pose); }
};

class SmithPredictor {
 public:
  // Simulated states kept for comparing measurements: 8 s at the default 1 ms
  // step, more than τv + measurement delay ever is.
  static constexpr std::size_t history_limit = 8192;
  static constexpr std::size_t command_limit = 512;   // sent, not yet simulated
  static constexpr std::size_t odometry_limit = 256;  // for the laser channel

  explicit SmithPredictor(const PredictorParams& params) noexcept;

  // Starts over at server time `now` with the robot in `state`, τv ahead.
  void reset(std::chrono::nanoseconds now, std::chrono::nanoseconds virtual_delay, const drive::State& state) noexcept;

  // A command sent to the robot, to be executed at `exec_time` (server clock).
  // One older than the simulation already is (τv just shrank) runs from the
  // simulation's present. False when the queue is full.
  [[nodiscard]] bool on_command(std::chrono::nanoseconds exec_time, const drive::Command& command) noexcept;

  // Forgets the measurement channels and the odometry kept for the laser one,
  // keeping the simulation: the robot's odometry has started a new frame.
  void reset_measurements() noexcept {
    odometry_channel_.reset();
    laser_channel_.reset();
    odometry_.clear();
  }

  // Runs the simulation up to `now + τv`.
  void advance(std::chrono::nanoseconds now) noexcept;

  // Odometry measured at `measured_at` (server clock). False (and ignored)
  // when that instant is not in the simulated history.
  [[nodiscard]] bool on_odometry(std::chrono::nanoseconds measured_at, const drive::State& odometry) noexcept;
  // Absolute localization (laser) measured at `measured_at`; compared with the
  // odometry of that instant. False when no odometry brackets it.
  [[nodiscard]] bool on_laser(std::chrono::nanoseconds measured_at, const Pose2& pose) noexcept;

  [[nodiscard]] Prediction prediction() const noexcept;
  // An odometry-frame pose placed in the world with the laser channel's correction.
  [[nodiscard]] Pose2 odometry_to_world(const Pose2& odometry_pose) const noexcept {
    return laser_channel_.apply(odometry_pose);
  }
  [[nodiscard]] std::chrono::nanoseconds virtual_delay() const noexcept { return virtual_delay_; }
  // A new τv for the commands from now on; the simulation follows at the next advance.
  void set_virtual_delay(std::chrono::nanoseconds virtual_delay) noexcept { virtual_delay_ = virtual_delay; }
  // The simulated state at a past instant (interpolated), if still in history.
  [[nodiscard]] std::optional<drive::State> simulated_at(std::chrono::nanoseconds t) const noexcept;

 private:
  struct TimedState {
    std::chrono::nanoseconds time{0};
    drive::State state;
  };
  struct TimedCommand {
    std::chrono::nanoseconds exec_time{0};
    drive::Command command;
  };
  struct TimedPose {
    std::chrono::nanoseconds time{0};
    Pose2 pose;
  };

  [[nodiscard]] std::optional<Pose2> odometry_at(std::chrono::nanoseconds t) const noexcept;
  [[nodiscard]] std::chrono::duration<double> filter_dt(std::chrono::nanoseconds now) noexcept;

  PredictorParams params_;
  std::chrono::nanoseconds virtual_delay_{0};
  std::chrono::nanoseconds sim_time_{0};
  std::chrono::nanoseconds last_filter_time_{0};
  drive::State sim_;
  drive::Command active_;

  RingBuffer<TimedState, history_limit> history_;

  std::array<TimedCommand, command_limit> commands_{};  // by execution time
  std::size_t commands_size_ = 0;

  RingBuffer<TimedPose, odometry_limit> odometry_;  // in time order, for the laser channel

  CorrectionChannel odometry_channel_;
  CorrectionChannel laser_channel_;
};

}  // namespace leadtime::predict
