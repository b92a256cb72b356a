#pragma once

// A recorded stretch of a session played back as the console's state frames
// (docs/protocols.md, thesis §4.3.1: any trial again, slowed down, from
// any viewpoint). What was recorded is what is shown: the robot's odometry
// and the commands sent; in a catching room the arm as the agent measured
// it, the agent's ball estimates with the trajectory and funnel projected
// from each, and the throws' outcomes. The prediction τv ahead is not
// recomputed: a replay shows the remote site as it was.
//
// Loaded whole (a trial is seconds of samples), then pure: frame_at(t).

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

#include "server/storage/database.hpp"
#include "shared/models/arm_kinematics.hpp"
#include "shared/models/ball_funnel.hpp"

namespace leadtime::server::experiments {

struct ReplayRange {
  std::int64_t session_id = 0;
  std::int64_t from_ns = 0;  // server clock
  std::int64_t to_ns = 0;
};

class Replay {
 public:
  // At most this many rows per stream; a longer stretch is refused.
  static constexpr std::size_t row_limit = 500'000;

  // `funnel`: how the trajectory is projected (the catching room's).
  // Throws leadtime::Error when the stretch holds more than row_limit rows of a stream.
  static Replay load(storage::Database& db, const ReplayRange& range, const models::FunnelParams& funnel,
                     const models::BallFilterParams& ball);

  [[nodiscard]] double duration_s() const noexcept { return static_cast<double>(range_.to_ns - range_.from_ns) * 1e-9; }
  [[nodiscard]] const ReplayRange& range() const noexcept { return range_; }
  [[nodiscard]] bool catching() const noexcept { return !arm_.empty(); }
  [[nodiscard]] std::size_t rows() const noexcept;

  // The state frame (docs/console-frames.md) at t_s into the stretch
  // (clamped to it); `seq` numbers the frames sent.
  [[nodiscard]] nlohmann::json frame_at(double t_s, std::uint64_t seq) const;

 private:
  struct Pose {
    std::int64_t at = 0;
    double x = 0, y = 0, heading = 0, speed = 0, turn = 0;
  };
  struct Command {
    std::int64_t at = 0;
    double speed = 0, curvature = 0, turn = 0;
    bool spin = false;
  };
  struct Arm {
    std::int64_t at = 0;
    models::JointVector q = models::JointVector::Zero();
    bool assisted = false;
    std::int64_t last_throw = 0;
    std::string verdict;
    double closest_m = 0;
  };
  struct Ball {
    std::int64_t at = 0;
    std::int64_t throw_number = 0;
    bool in_flight = false;
    models::BallEstimate estimate;
  };

  ReplayRange range_;
  models::FunnelParams funnel_;
  models::BallFilterParams ball_params_;
  std::vector<Pose> poses_;
  std::vector<Command> commands_;
  std::vector<Arm> arm_;
  std::vector<Ball> balls_;
};

}  // namespace leadtime::server::experiments
