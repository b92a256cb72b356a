#include "server/predict/smith_predictor.hpp"

#include <algorithm>

namespace leadtime::predict {

using std::chrono::nanoseconds;

namespace {

Pose2 pose_of(const drive::State& s) noexcept { return Pose2{s.x_m, s.y_m, s.heading_rad}; }

double lerp(double a, double b, double f) noexcept { return a + (b - a) * f; }

double lerp_angle(double a, double b, double f) noexcept {
  return drive::wrap_angle(a + drive::wrap_angle(b - a) * f);
}

// Where `t` falls between two stamped samples: 0 at `t0`, 1 at `t1`.
double fraction(nanoseconds t0, nanoseconds t1, nanoseconds t) noexcept {
  return t1 > t0 ? std::chrono::duration<double>(t - t0) / std::chrono::duration<double>(t1 - t0) : 0.0;
}

}  // namespace

SmithPredictor::SmithPredictor(const PredictorParams& params) noexcept
    : params_(params),
      odometry_channel_(params.odometry_time_constant),
      laser_channel_(params.laser_time_constant) {}

void SmithPredictor::reset(nanoseconds now, nanoseconds virtual_delay, const drive::State& state) noexcept {
  virtual_delay_ = virtual_delay;
  sim_time_ = now + virtual_delay;
  last_filter_time_ = now;
  sim_ = state;
  active_ = drive::Command{};
  history_.clear();
  commands_size_ = 0;
  odometry_.clear();
  odometry_channel_.reset();
  laser_channel_.reset();
  // No command can reach the robot before now + τv: until then it stays as it is.
  history_.push({now, sim_});
  history_.push({sim_time_, sim_});
}

bool SmithPredictor::on_command(nanoseconds exec_time, const drive::Command& command) noexcept {
  if (commands_size_ == command_limit) return false;
  exec_time = std::max(exec_time, sim_time_);
  // Execution times normally only grow; keep the queue sorted if they do not.
  std::size_t i = commands_size_;
  while (i > 0 && commands_[i - 1].exec_time > exec_time) {
    commands_[i] = commands_[i - 1];
    --i;
  }
  commands_[i] = {exec_time, command};
  ++commands_size_;
  return true;
}

std::chrono::duration<double> SmithPredictor::filter_dt(nanoseconds now) noexcept {
  const auto dt = std::chrono::duration<double>(std::max(nanoseconds{0}, now - last_filter_time_));
  last_filter_time_ = std::max(last_filter_time_, now);
  return dt;
}

void SmithPredictor::advance(nanoseconds now) noexcept {
  const nanoseconds target = now + virtual_delay_;
  std::size_t applied = 0;
  while (sim_time_ + params_.step <= target) {
    // The robot runs each command from its execution time on.
    while (applied < commands_size_ && commands_[applied].exec_time <= sim_time_) {
      active_ = commands_[applied].command;
      ++applied;
    }
    sim_ = drive::step(params_.robot, sim_, active_, params_.step);
    sim_time_ += params_.step;
    history_.push({sim_time_, sim_});
  }
  if (applied > 0) {
    std::copy(commands_.begin() + static_cast<std::ptrdiff_t>(applied),
              commands_.begin() + static_cast<std::ptrdiff_t>(commands_size_), commands_.begin());
    commands_size_ -= applied;
  }
  const auto dt = filter_dt(now);
  odometry_channel_.step(dt);
  laser_channel_.step(dt);
}

std::optional<drive::State> SmithPredictor::simulated_at(nanoseconds t) const noexcept {
  if (history_.empty()) return std::nullopt;
  const auto at = [&](std::size_t i) -> const TimedState& { return history_[i]; };
  if (t < at(0).time || t > history_.newest().time) return std::nullopt;
  // The first entry not before t.
  std::size_t lo = 0;
  std::size_t hi = history_.size() - 1;
  while (lo < hi) {
    const std::size_t mid = (lo + hi) / 2;
    if (at(mid).time < t) {
      lo = mid + 1;
    } else {
      hi = mid;
    }
  }
  if (lo == 0) return at(0).state;
  const TimedState& a = at(lo - 1);
  const TimedState& b = at(lo);
  const double f = fraction(a.time, b.time, t);
  return drive::State{lerp(a.state.x_m, b.state.x_m, f), lerp(a.state.y_m, b.state.y_m, f),
                      lerp_angle(a.state.heading_rad, b.state.heading_rad, f),
                      lerp(a.state.speed_mps, b.state.speed_mps, f),
                      lerp(a.state.turn_rate_radps, b.state.turn_rate_radps, f)};
}

bool SmithPredictor::on_odometry(nanoseconds measured_at, const drive::State& odometry) noexcept {
  const auto simulated = simulated_at(measured_at);
  if (!simulated) return false;
  odometry_channel_.measure(pose_of(*simulated), pose_of(odometry));
  // Kept in time order for the laser channel; a late sample is not inserted.
  if (odometry_.empty() || measured_at > odometry_.newest().time) odometry_.push({measured_at, pose_of(odometry)});
  return true;
}

std::optional<Pose2> SmithPredictor::odometry_at(nanoseconds t) const noexcept {
  for (std::size_t i = odometry_.size(); i-- > 1;) {
    const TimedPose& a = odometry_[i - 1];
    const TimedPose& b = odometry_[i];
    if (a.time <= t && t <= b.time) {
      const double f = fraction(a.time, b.time, t);
      return Pose2{lerp(a.pose.x_m, b.pose.x_m, f), lerp(a.pose.y_m, b.pose.y_m, f),
                   lerp_angle(a.pose.heading_rad, b.pose.heading_rad, f)};
    }
  }
  return std::nullopt;
}

bool SmithPredictor::on_laser(nanoseconds measured_at, const Pose2& pose) noexcept {
  const auto odometry = odometry_at(measured_at);
  if (!odometry) return false;
  laser_channel_.measure(*odometry, pose);
  return true;
}

Prediction SmithPredictor::prediction() const noexcept {
  Prediction p;
  p.time = sim_time_;
  p.simulated = sim_;
  const Pose2 corrected = laser_channel_.apply(odometry_channel_.apply(pose_of(sim_)));
  p.corrected = sim_;
  p.corrected.x_m = corrected.x_m;
  p.corrected.y_m = corrected.y_m;
  p.corrected.heading_rad = corrected.heading_rad;
  p.laser = laser_channel_;
  return p;
}

}  // namespace leadtime::predict
