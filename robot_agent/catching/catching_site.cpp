#include "robot_agent/catching/catching_site.hpp"

#include <algorithm>
#include <string>

#include "shared/core/error.hpp"
#include "shared/models/ballistics.hpp"

namespace leadtime::agent {

using std::chrono::nanoseconds;

namespace {

// Once the ball is this far past the window's plane it cannot enter the can
// (its opening faces the launcher): the throw is missed.
constexpr double passed_by_m = 0.3;

vision::SimCameraParams seeded(vision::SimCameraParams camera, std::uint64_t seed) {
  camera.seed = seed;
  return camera;
}

}  // namespace

CatchingSiteParams simulated_catching_site(const world::WorldMap& map, const std::filesystem::path& pattern_file,
                                           const std::filesystem::path& calibration_file, std::uint64_t seed) {
  if (!map.arm) throw Error(map.source + ": the map has no arm line: not a catching room");
  CatchingSiteParams p;
  p.placement = models::place_arm(*map.arm);
  p.pattern = load_throw_pattern(pattern_file, p.launcher);
  p.calibration = vision::load_stereo_calibration(calibration_file);
  p.scene.map = map;
  p.scene.boxes = vision::catching_room_distractors();
  p.seed = seed;
  return p;
}

void validate(const CatchingSiteParams& p) {
  if (p.placement.arm == nullptr) throw Error("catching site: no arm");
  if (p.pattern.empty() && p.recorded.empty()) throw Error("catching site: the throw pattern has no throws");
  for (const RecordedThrow& r : p.recorded) {
    if (r.points.size() < 2) {
      throw Error("catching site: recorded throw " + std::to_string(r.number) + " has fewer than two points");
    }
  }
  if (p.step <= nanoseconds{0}) throw Error("catching site: step must be positive");
  if (p.frame_period <= nanoseconds{0} || p.frame_period % p.step != nanoseconds{0}) {
    throw Error("catching site: frame_period must be a positive whole number of steps");
  }
  if (!(p.ball_radius_m > 0.0)) throw Error("catching site: ball_radius_m must be positive");
  if (!(p.pixel_sigma > 0.0)) throw Error("catching site: pixel_sigma must be positive");
  if (p.throw_timeout <= nanoseconds{0}) throw Error("catching site: throw_timeout must be positive");
}

CatchingSite::CatchingSite(CatchingSiteParams params, nanoseconds start)
    : params_((validate(params), std::move(params))),
      launcher_(params_.launcher, static_cast<unsigned>(params_.seed)),
      rig_(std::make_shared<vision::SimStereoRig>(params_.calibration, params_.scene,
                                                  seeded(params_.camera, params_.seed))),
      tracker_(params_.calibration, params_.vision),
      filter_(params_.filter),
      controller_(params_.placement,
                  [this] {
                    models::ArmControllerParams c = params_.controller;
                    c.ball = params_.filter;
                    return c;
                  }()),
      judge_(params_.placement.arm->can_radius_m, params_.ball_radius_m),
      window_plane_x_m_(controller_.window().plane_x_m),
      next_step_(start),
      next_frame_(start),
      truth_time_(start),
      reload_at_(start) {}

void CatchingSite::command_arm(std::uint64_t sequence, models::ArmControl control,
                               const Eigen::Vector3d& base_target_room_m) noexcept {
  controller_.command(control, base_target_room_m);
  applied_sequence_ = sequence;
}

void CatchingSite::request_throw(std::uint32_t number) noexcept {
  if (number == throws_fired_ + 1) {
    requested_ = number;
  } else if (number > throws_fired_ + 1) {
    ++counters_.throw_requests_ignored;
  }
}

void CatchingSite::new_session() noexcept {
  // A throw of the old session still flying is not the new session's: it is
  // abandoned, unreported, and the next ball loads after the reload.
  if (ball_ == BallPhase::flying) {
    ball_ = BallPhase::gone;
    reload_at_ = next_step_ + params_.reload;
    recording_ = nullptr;
    player_.reset();
    controller_.clear_catch();
    filter_.reset();
    tracker_.reset_flight();
  }
  applied_sequence_ = 0;
  requested_ = 0;
  throws_fired_ = 0;
  tracked_throw_ = 0;
  last_throw_.reset();
}

std::optional<Eigen::Vector3d> CatchingSite::true_ball() const noexcept {
  switch (ball_) {
    case BallPhase::loaded: return params_.launcher.muzzle_m;
    case BallPhase::flying: return truth_.position_m;
    case BallPhase::gone: return std::nullopt;
  }
  return std::nullopt;
}

std::optional<Eigen::Vector3d> CatchingSite::ball_at(nanoseconds t) const {
  if (ball_ != BallPhase::flying) return true_ball();
  if (recording_ != nullptr) return recorded_position(std::chrono::duration<double>(t - current_.launched_at).count());
  const double dt = std::chrono::duration<double>(t - truth_time_).count();
  return models::propagate(params_.filter.ballistics, truth_, dt).position_m;
}

void CatchingSite::fire(nanoseconds t) {
  const LauncherSetting setting =
      params_.pattern.empty() ? LauncherSetting{} : params_.pattern[next_setting_ % params_.pattern.size()];
  if (!params_.recorded.empty()) {
    recording_ = &params_.recorded[next_setting_ % params_.recorded.size()];
    player_.emplace(*recording_);
    filter_.reset();
    tracked_throw_ = throws_fired_ + 1;
    truth_.position_m = recording_->points.front().position_m;
    truth_.velocity_mps.setZero();
  } else {
    truth_ = launcher_.fire(setting);
  }
  ++next_setting_;
  truth_time_ = t;
  ball_ = BallPhase::flying;
  ++throws_fired_;
  current_ = ThrowRecord{};
  current_.number = throws_fired_;
  current_.setting = setting;
  current_.launched_at = t;
  judge_.start();
}

void CatchingSite::end_throw(nanoseconds t, ThrowOutcome outcome) {
  if (outcome != ThrowOutcome::caught) judge_.end_missed();
  current_.ended_at = t;
  current_.outcome = judge_.outcome();
  current_.closest_m = judge_.closest_m();
  ++(current_.outcome == ThrowOutcome::caught ? counters_.caught : counters_.missed);
  last_throw_ = current_;
  ball_ = BallPhase::gone;
  recording_ = nullptr;
  player_.reset();
  reload_at_ = t + params_.reload;
  controller_.clear_catch();
  just_ended_ = current_;
}

void CatchingSite::fly(nanoseconds t) {
  const double dt = std::chrono::duration<double>(params_.step).count();
  const Eigen::Vector3d from = truth_.position_m;
  bool recording_over = false;
  if (recording_ != nullptr) {
    const double elapsed_s = std::chrono::duration<double>(t + params_.step - current_.launched_at).count();
    truth_.position_m = recorded_position(elapsed_s);
    truth_.velocity_mps = (truth_.position_m - from) / dt;
    recording_over = elapsed_s > recording_->points.back().t_s;
  } else {
    truth_ = models::ballistic_step(params_.filter.ballistics, truth_, dt);
  }
  truth_time_ = t + params_.step;
  const Eigen::Vector3d& to = truth_.position_m;

  const Eigen::Isometry3d base_T_room = params_.placement.room_T_base.inverse();
  const double before = (base_T_room * from).x() - window_plane_x_m_;
  const double after = (base_T_room * to).x() - window_plane_x_m_;
  if (!current_.crossing_m && before > 0.0 && after <= 0.0) {
    const double f = before / (before - after);
    current_.crossing_m = from + f * (to - from);
    current_.crossing_time = t + std::chrono::duration_cast<nanoseconds>(f * params_.step);
  }

  if (judge_.observe(from, to, controller_.can()) == ThrowOutcome::caught) {
    end_throw(truth_time_, ThrowOutcome::caught);
  } else if (to.z() < params_.floor_z_m + params_.ball_radius_m ||
             to.x() < params_.back_wall_x_m + params_.ball_radius_m || after < -passed_by_m || recording_over ||
             truth_time_ - current_.launched_at > params_.throw_timeout) {
    end_throw(truth_time_, ThrowOutcome::missed);
  }
}

void CatchingSite::update_filter(nanoseconds time, const Eigen::Vector3d& p) {
  const Eigen::Matrix3d r = tracker_.geometry().point_covariance(p, params_.pixel_sigma);
  switch (filter_.update(time, p, r)) {
    case models::BallUpdate::started:
    case models::BallUpdate::accepted:
    case models::BallUpdate::restarted: ++counters_.filter_updates; break;
    case models::BallUpdate::outlier: ++counters_.filter_outliers; break;
    case models::BallUpdate::rejected_invalid:
    case models::BallUpdate::rejected_old: ++counters_.filter_refused; break;
  }
}

Eigen::Vector3d CatchingSite::recorded_position(double elapsed_s) const noexcept {
  const auto& points = recording_->points;
  if (elapsed_s <= points.front().t_s) return points.front().position_m;
  for (std::size_t i = 1; i < points.size(); ++i) {
    if (elapsed_s <= points[i].t_s) {
      const double f = (elapsed_s - points[i - 1].t_s) / (points[i].t_s - points[i - 1].t_s);
      return points[i - 1].position_m + f * (points[i].position_m - points[i - 1].position_m);
    }
  }
  return points.back().position_m;
}

vision::BallObservation CatchingSite::play_recorded(nanoseconds t) {
  vision::BallObservation seen;
  seen.time = t;
  seen.verdict = vision::BallVerdict::not_in_left;
  if (!player_) return seen;
  seen.flight_phase = vision::FlightPhase::in_flight;
  seen.throw_start = current_.launched_at;
  for (const RecordedPoint& p : player_->due(std::chrono::duration<double>(t - current_.launched_at).count())) {
    update_filter(current_.launched_at + std::chrono::duration_cast<nanoseconds>(std::chrono::duration<double>(p.t_s)),
                  p.position_m);
    seen.verdict = vision::BallVerdict::seen;
    seen.room_p_m = p.position_m;
  }
  if (filter_.estimate().valid && ball_ == BallPhase::flying) controller_.on_ball_estimate(filter_.estimate());
  return seen;
}

void CatchingSite::track(const vision::BallObservation& seen) {
  const auto update = [this](nanoseconds time, const Eigen::Vector3d& p) { update_filter(time, p); };
  if (seen.flight_event == vision::FlightEvent::throw_started) {
    // A new track from the fixes since the launch the vision estimated.
    filter_.reset();
    tracked_throw_ = throws_fired_;
    const vision::FlightState& flight = tracker_.flight();
    for (std::size_t i = 0; i < flight.history_count; ++i) {
      if (flight.history[i].time >= seen.throw_start) update(flight.history[i].time, flight.history[i].room_p_m);
    }
  } else if (seen.in_flight() && seen.room_p_m) {
    update(seen.time, *seen.room_p_m);
  }
  // Once the throw is over (caught, or past the arm) the last estimates are
  // stale: the catcher goes home instead of chasing them.
  if (seen.in_flight() && filter_.estimate().valid && ball_ == BallPhase::flying) {
    controller_.on_ball_estimate(filter_.estimate());
  }
}

SiteFrame CatchingSite::camera_frame(nanoseconds t) {
  vision::BallObservation seen;
  std::chrono::steady_clock::duration vision_duration{0};
  if (!params_.recorded.empty()) {
    seen = play_recorded(t);
  } else {
    const vision::BallPath path = [this](nanoseconds at) { return ball_at(at); };
    const vision::StereoFrame frame = rig_->render_pair(t, path, frame_index_++);
    const auto began = std::chrono::steady_clock::now();
    seen = tracker_.process(frame.left, frame.right, t);
    vision_duration = std::chrono::steady_clock::now() - began;
    track(seen);
  }
  ++counters_.frames;
  if (seen.room_p_m) ++counters_.seen;

  SiteFrame report;
  report.time = t;
  report.seen = seen;
  report.vision_duration = std::chrono::duration_cast<nanoseconds>(vision_duration);
  report.estimate = filter_.estimate();
  report.ball_in_flight = seen.in_flight() && ball_ == BallPhase::flying;
  report.throw_number = tracked_throw_;
  report.arm = controller_.state();
  report.assisted = controller_.assisted();
  report.last_command_sequence = applied_sequence_;
  report.throws_fired = throws_fired_;
  report.last_throw = last_throw_;
  return report;
}

void CatchingSite::start_at(nanoseconds t) noexcept {
  const nanoseconds shift = t - next_step_;
  next_step_ += shift;
  next_frame_ += shift;
  truth_time_ += shift;
  reload_at_ += shift;
  current_.launched_at += shift;
}

void CatchingSite::begin_step(nanoseconds t) {
  if (ball_ == BallPhase::gone && t >= reload_at_) ball_ = BallPhase::loaded;
  if (ball_ == BallPhase::loaded && requested_ == throws_fired_ + 1) fire(t);
}

std::optional<SiteFrame> CatchingSite::frame_due(nanoseconds t) {
  if (t < next_frame_) return std::nullopt;
  SiteFrame frame = camera_frame(t);
  next_frame_ += params_.frame_period;
  return frame;
}

void CatchingSite::end_step(nanoseconds t) {
  if (ball_ == BallPhase::flying) fly(t);
  controller_.step(std::chrono::duration<double>(params_.step));
  next_step_ += params_.step;
}

void CatchingSite::advance(nanoseconds now, CatchingSiteObserver& observer) {
  while (next_step_ <= now) {
    const nanoseconds t = next_step_;
    begin_step(t);
    if (const auto frame = frame_due(t)) observer.on_frame(*frame);
    end_step(t);
    if (just_ended_) {
      observer.on_throw_end(*just_ended_);
      just_ended_.reset();
    }
  }
}

void CatchingSite::write(nanoseconds t, const RobotCommand& command) {
  for (const TimedArmCommand& c : command.arm) command_arm(c.sequence, c.control, c.base_target_room_m);
  // Once, when the watchdog stops the arm: from then on it holds where it comes to rest.
  if (command.arm_watchdog_stop && !arm_stopped_) controller_.stop();
  arm_stopped_ = command.arm_watchdog_stop;
  begin_step(t);
}

void CatchingSite::read(nanoseconds t, RobotState& state) {
  // The core gets what it reports; what the vision saw stays with the observers of advance().
  if (just_ended_) {
    state.catching.throw_ended = static_cast<const ThrowResult&>(*just_ended_);
    just_ended_.reset();
  }
  if (const auto frame = frame_due(t)) state.catching.frame = static_cast<const CatchingFrame&>(*frame);
}

void CatchingSite::run_cycle(nanoseconds t) { end_step(t); }

}  // namespace leadtime::agent
