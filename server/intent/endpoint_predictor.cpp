#include "server/intent/endpoint_predictor.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "shared/core/error.hpp"

namespace leadtime::intent {

namespace {

void require(bool ok, const char* field, const std::string& why) {
  if (!ok) throw Error(std::string("endpoint predictor: ") + field + " " + why);
}

// The MJ speed profile normalised to a peak of 1, as a function of τ.
double bell(double tau) noexcept {
  return mj_shape_rate(tau) / mj_peak_speed_factor;
}

}  // namespace

const char* to_string(PredictionStatus status) noexcept {
  switch (status) {
    case PredictionStatus::available:
      return "available";
    case PredictionStatus::too_few_samples:
      return "too few samples";
    case PredictionStatus::no_movement:
      return "no movement";
    case PredictionStatus::before_peak:
      return "before the speed peak";
    case PredictionStatus::time_not_increasing:
      return "time stamp not increasing";
    case PredictionStatus::position_not_finite:
      return "position not finite";
    case PredictionStatus::position_absurd:
      return "position absurd";
  }
  return "?";
}

const char* to_string(MotionPhase phase) noexcept {
  switch (phase) {
    case MotionPhase::idle:
      return "idle";
    case MotionPhase::accelerating:
      return "accelerating";
    case MotionPhase::decelerating:
      return "decelerating";
  }
  return "?";
}

EndpointPredictorParams EndpointPredictorParams::for_xr_controller() noexcept {
  EndpointPredictorParams p;
  p.filter.position_noise_m = 0.0015;
  p.filter.snap_psd = 3.0e7;
  return p;
}

void validate(const EndpointPredictorParams& p) {
  require(p.filter.position_noise_m > 0.0, "filter.position_noise_m", "must be > 0");
  require(p.filter.snap_psd > 0.0, "filter.snap_psd", "must be > 0");
  require(p.history_capacity >= 16, "history_capacity", "must be at least 16 samples");
  require(p.fit_sample_limit >= 16, "fit_sample_limit", "must be at least 16 samples");
  require(p.settle_samples >= 2, "settle_samples", "must be at least 2");
  require(p.max_gap_s > 0.0, "max_gap_s", "must be > 0");
  require(p.workspace_radius_m > 0.0, "workspace_radius_m", "must be > 0");
  require(p.max_hand_speed_mps > 0.0, "max_hand_speed_mps", "must be > 0");
  require(p.jump_tolerance_m >= 0.0, "jump_tolerance_m", "must be ≥ 0");
  require(p.restart_after_jumps >= 1, "restart_after_jumps", "must be ≥ 1");
  require(p.onset_speed_mps > 0.0, "onset_speed_mps", "must be > 0");
  require(p.onset_confirm_s >= 0.0, "onset_confirm_s", "must be ≥ 0");
  require(p.pre_onset_s >= 0.0, "pre_onset_s", "must be ≥ 0");
  require(p.peak_drop_fraction > 0.0 && p.peak_drop_fraction < 1.0, "peak_drop_fraction", "must be in (0, 1)");
  require(p.min_peak_speed_mps >= p.onset_speed_mps, "min_peak_speed_mps", "must be ≥ onset_speed_mps");
  require(p.rest_speed_mps > 0.0 && p.rest_speed_mps <= p.onset_speed_mps, "rest_speed_mps",
          "must be in (0, onset_speed_mps]");
  require(p.rest_time_s > 0.0, "rest_time_s", "must be > 0");
  require(p.noise_speed_factor >= 0.0, "noise_speed_factor", "must be ≥ 0");
  require(p.early_prediction_lead_s >= 0.0, "early_prediction_lead_s", "must be ≥ 0");
  require(p.min_duration_s > 0.0, "min_duration_s", "must be > 0");
  require(p.max_duration_s > p.min_duration_s, "max_duration_s", "must be > min_duration_s");
  require(p.refit_interval_s > 0.0, "refit_interval_s", "must be > 0");
  require(p.peak_search_s >= 0.0 && p.peak_search_s < p.max_duration_s, "peak_search_s",
          "must be in [0, max_duration_s)");
  require(p.correction_onset_speed_mps > 0.0, "correction_onset_speed_mps", "must be > 0");
  require(p.min_submovement_spacing_s >= 0.0, "min_submovement_spacing_s", "must be ≥ 0");
  require(p.max_prediction_reach_m > 0.0, "max_prediction_reach_m", "must be > 0");
}

EndpointPredictor::EndpointPredictor(const EndpointPredictorParams& params) : params_(params), filter_(params.filter) {
  validate(params_);
  history_.resize(params_.history_capacity);
  fit_points_.resize(params_.fit_sample_limit + 1);
}

void EndpointPredictor::reset() noexcept {
  head_ = 0;
  stored_ = 0;
  accepted_since_start_ = 0;
  jumps_in_a_row_ = 0;
  moving_ = false;
  has_model_ = false;
  ended_ = false;
  frozen_.clear(Eigen::Vector3d::Zero());
  current_fitted_ = false;
  current_early_ = false;
  phase_ = MotionPhase::idle;
  above_onset_since_s_ = -1.0;
  below_rest_since_s_ = -1.0;
}

MinimumJerkSum EndpointPredictor::model() const noexcept {
  MinimumJerkSum m = frozen_;
  if (current_fitted_) (void)m.add(current_);
  return m;
}

PredictionStatus EndpointPredictor::check(const HandSample& s) noexcept {
  if (!std::isfinite(s.time_s)) return PredictionStatus::time_not_increasing;
  if (!s.position_m.allFinite()) return PredictionStatus::position_not_finite;
  if (s.position_m.norm() > params_.workspace_radius_m) return PredictionStatus::position_absurd;
  if (accepted_since_start_ == 0) return PredictionStatus::available;
  const double dt = s.time_s - last_time_s_;
  if (!(dt > 0.0)) return PredictionStatus::time_not_increasing;
  if (dt <= params_.max_gap_s &&
      (s.position_m - last_position_m_).norm() > params_.max_hand_speed_mps * dt + params_.jump_tolerance_m) {
    if (++jumps_in_a_row_ < params_.restart_after_jumps) return PredictionStatus::position_absurd;
    reset();  // the device itself moved (re-centred, re-tracked): start over where it is now
  }
  return PredictionStatus::available;
}

void EndpointPredictor::store(const HandSample& s) noexcept {
  history_[head_] = Stored{s.time_s, s.position_m, filter_.state().velocity_mps()};
  head_ = (head_ + 1) % history_.size();
  stored_ = std::min(stored_ + 1, history_.size());
}

EndpointPrediction EndpointPredictor::update(const HandSample& s) noexcept {
  const PredictionStatus refused = check(s);
  if (refused != PredictionStatus::available) return result(refused, false);
  jumps_in_a_row_ = 0;

  if (accepted_since_start_ == 0 || s.time_s - last_time_s_ > params_.max_gap_s) {
    reset();
    filter_.reset(s.position_m);
  } else {
    filter_.update(s.time_s - last_time_s_, s.position_m);
  }
  last_time_s_ = s.time_s;
  last_position_m_ = s.position_m;
  ++accepted_since_start_;
  store(s);
  if (accepted_since_start_ < params_.settle_samples) return result(PredictionStatus::too_few_samples, true);

  track_movement(s.time_s);
  if (ended_ || has_model_) return result(PredictionStatus::available, true);
  return result(moving_ ? PredictionStatus::before_peak : PredictionStatus::no_movement, true);
}

KinematicPoint EndpointPredictor::base_at(double t_s) const noexcept {
  return frozen_.evaluate(t_s);
}

KinematicPoint EndpointPredictor::current_at(double t_s) const noexcept {
  if (!current_fitted_) return KinematicPoint{};
  return evaluate(MinimumJerk{Eigen::Vector3d::Zero(), current_.displacement_m, current_.start_s, current_.duration_s},
                  t_s);
}

void EndpointPredictor::begin_sub_movement(double onset_s) noexcept {
  phase_ = MotionPhase::accelerating;
  sub_onset_s_ = onset_s;
  window_begin_s_ = onset_s - params_.pre_onset_s;
  peak_speed_mps_ = 0.0;
  peak_time_s_ = onset_s;
  current_fitted_ = false;
  current_early_ = false;
  last_fit_s_ = -1.0e300;
  above_onset_since_s_ = -1.0;
}

void EndpointPredictor::track_movement(double t) noexcept {
  const HandState& st = filter_.state();
  const double raw_speed = st.velocity_mps().norm();
  // Thresholds never below what the sensor's noise alone makes the filtered
  // speed reach (an XR controller's millimetres at 90 Hz: tenths of m/s).
  const double noise_speed = params_.noise_speed_factor * filter_.velocity_sigma_mps();
  const double onset_speed = std::max(params_.onset_speed_mps, noise_speed);
  const double rest_speed = std::max(params_.rest_speed_mps, 0.75 * noise_speed);
  const double correction_speed = std::max(params_.correction_onset_speed_mps, noise_speed);
  const double min_peak_speed = std::max(params_.min_peak_speed_mps, 1.5 * onset_speed);

  if (moving_) {
    if (raw_speed < rest_speed) {
      if (below_rest_since_s_ < 0.0) below_rest_since_s_ = t;
      if (t - below_rest_since_s_ >= params_.rest_time_s) {
        moving_ = false;
        ended_ = has_model_;
        rest_position_m_ = st.position_m();
        rest_time_s_ = t;
        phase_ = MotionPhase::idle;
        above_onset_since_s_ = -1.0;
        return;
      }
    } else {
      below_rest_since_s_ = -1.0;
    }
  }

  if (!moving_) {
    if (raw_speed > onset_speed) {
      if (above_onset_since_s_ < 0.0) above_onset_since_s_ = t;
      if (t - above_onset_since_s_ >= params_.onset_confirm_s) {
        moving_ = true;
        ended_ = false;
        has_model_ = false;
        below_rest_since_s_ = -1.0;
        frozen_.clear(Eigen::Vector3d::Zero());
        begin_sub_movement(above_onset_since_s_);
      }
    } else {
      above_onset_since_s_ = -1.0;
    }
    return;
  }

  const KinematicPoint base = base_at(t);
  constexpr double min_rise_s = 0.03;  // a peak needs this much rise behind it
  if (phase_ == MotionPhase::accelerating) {
    const Eigen::Vector3d v = st.velocity_mps() - base.velocity_mps;
    speed_mps_ = v.norm();
    if (speed_mps_ > peak_speed_mps_) {
      peak_speed_mps_ = speed_mps_;
      peak_time_s_ = t;
    } else if (t - sub_onset_s_ >= min_rise_s && speed_mps_ < peak_speed_mps_ * (1.0 - params_.peak_drop_fraction)) {
      phase_ = MotionPhase::decelerating;
      above_onset_since_s_ = -1.0;
      if (peak_speed_mps_ < min_peak_speed) {
        current_fitted_ = false;  // a bump, not a sub-movement
        if (frozen_.size() == 0) {
          // No reach at all: an early fit of it is no model (its goal would stay the endpoint).
          moving_ = false;
          has_model_ = false;
          phase_ = MotionPhase::idle;
        }
        return;
      }
      if (fit(peak_time_s_, true)) current_early_ = false;
      last_fit_s_ = t;
      return;
    }
    if (t - sub_onset_s_ >= min_rise_s && t - last_fit_s_ >= params_.refit_interval_s) {
      const double h = time_to_speed_peak_s(v, st.acceleration_mps2() - base.acceleration_mps2,
                                            st.jerk_mps3() - base.jerk_mps3, params_.early_prediction_lead_s);
      if (h >= 0.0 && h <= params_.early_prediction_lead_s) {
        if (fit(t + h, false)) current_early_ = true;
        last_fit_s_ = t;
      }
    }
    return;
  }

  // Decelerating: refine the fit while the sub-movement lasts, and watch
  // for a rise the model does not explain — a corrective sub-movement.
  if (current_fitted_ && t - last_fit_s_ >= params_.refit_interval_s && t <= current_.start_s + current_.duration_s) {
    (void)fit(peak_time_s_, true);
    last_fit_s_ = t;
  }
  const Eigen::Vector3d explained = base.velocity_mps + current_at(t).velocity_mps;
  const double residual = (st.velocity_mps() - explained).norm();
  if (residual > correction_speed && t - peak_time_s_ >= params_.min_submovement_spacing_s) {
    if (above_onset_since_s_ < 0.0) above_onset_since_s_ = t;
    if (t - above_onset_since_s_ >= params_.onset_confirm_s) {
      if (current_fitted_ && !frozen_.add(current_)) return;  // no room for more: keep what there is
      begin_sub_movement(above_onset_since_s_);
    }
  } else {
    above_onset_since_s_ = -1.0;
  }
}

bool EndpointPredictor::fit(double peak_s, bool free_peak) noexcept {
  // The samples since the window began, oldest first, decimated.
  std::size_t n = 0;
  while (n < stored_) {
    const std::size_t i = (head_ + history_.size() - 1 - n) % history_.size();
    if (history_[i].time_s < window_begin_s_) break;
    ++n;
  }
  const std::size_t limit = params_.fit_sample_limit;
  const std::size_t stride = (n + limit - 1) / std::max<std::size_t>(limit, 1);
  const bool first = frozen_.size() == 0;
  std::size_t m = 0;
  for (std::size_t k = 0; k < n && m < fit_points_.size(); k += std::max<std::size_t>(stride, 1)) {
    const Stored& s = history_[(head_ + history_.size() - n + k) % history_.size()];
    const KinematicPoint base = base_at(s.time_s);
    fit_points_[m++] = FitPoint{s.time_s, (s.velocity_mps - base.velocity_mps).norm(),
                                first ? s.position_m : Eigen::Vector3d(s.position_m - base.position_m)};
  }
  if (m < 6) return false;

  // Start and end: the symmetric MJ speed profile around the peak, of the
  // duration that fits best (its height by least squares each time). After
  // the peak the peak's time is refined too: tremor ripples the flat top of
  // the speed, so its maximum can be tens of ms off the profile's centre.
  const auto misfit = [&](double centre_s, double duration_s) noexcept {
    double gv = 0.0, gg = 0.0, vv = 0.0;
    for (std::size_t i = 0; i < m; ++i) {
      const double g = bell((fit_points_[i].time_s - centre_s) / duration_s + 0.5);
      gv += g * fit_points_[i].speed_mps;
      gg += g * g;
      vv += fit_points_[i].speed_mps * fit_points_[i].speed_mps;
    }
    return gg > 0.0 ? vv - gv * gv / gg : vv;
  };
  const double lo = params_.min_duration_s, hi = params_.max_duration_s;
  double best_duration = lo, best_peak = peak_s, best = misfit(peak_s, lo);
  const auto search_duration = [&](double from_s, double to_s, double step_s) noexcept {
    for (double d = std::max(lo, from_s); d <= std::min(hi, to_s) + 1e-9; d += step_s) {
      const double e = misfit(best_peak, d);
      if (e < best) {
        best = e;
        best_duration = d;
      }
    }
  };
  const auto search_peak = [&](double half_range_s, double step_s) noexcept {
    const double centre = best_peak;
    for (double p = centre - half_range_s; p <= centre + half_range_s + 1e-9; p += step_s) {
      const double e = misfit(p, best_duration);
      if (e < best) {
        best = e;
        best_peak = p;
      }
    }
  };
  constexpr double coarse_s = 0.02, fine_s = 0.002;
  search_duration(lo, hi, coarse_s);
  search_duration(best_duration - coarse_s, best_duration + coarse_s, fine_s);
  if (free_peak) {
    search_peak(params_.peak_search_s, fine_s);
    search_duration(best_duration - coarse_s, best_duration + coarse_s, fine_s);
    search_peak(fine_s, fine_s / 4.0);
  }
  peak_s = best_peak;
  const double start_s = peak_s - 0.5 * best_duration;

  // Per axis: residual position = c + D·s(τ), two unknowns, one shared
  // normal matrix.
  double sb = 0.0, sbb = 0.0, max_b = 0.0;
  Eigen::Vector3d sy = Eigen::Vector3d::Zero(), sby = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < m; ++i) {
    const double b = mj_shape((fit_points_[i].time_s - start_s) / best_duration);
    sb += b;
    sbb += b * b;
    sy += fit_points_[i].position_m;
    sby += b * fit_points_[i].position_m;
    max_b = std::max(max_b, b);
  }
  const double count = static_cast<double>(m);
  const double det = count * sbb - sb * sb;
  if (max_b < 0.02 || !(det > 1e-9 * count * count)) return false;  // too little of the movement seen
  const Eigen::Vector3d extent = (count * sby - sb * sy) / det;
  const Eigen::Vector3d offset = (sy - extent * sb) / count;
  const Eigen::Vector3d endpoint = (first ? offset : frozen_.goal_m()) + extent;
  if (!endpoint.allFinite() || (endpoint - last_position_m_).norm() > params_.max_prediction_reach_m) return false;

  if (first) frozen_.clear(offset);
  if (free_peak) peak_time_s_ = peak_s;  // the next refinement searches around this
  current_ = MinimumJerkSum::Component{extent, start_s, best_duration};
  current_fitted_ = true;
  has_model_ = true;
  return true;
}

EndpointPrediction EndpointPredictor::result(PredictionStatus status, bool accepted) const noexcept {
  EndpointPrediction r;
  r.status = status;
  r.sample_accepted = accepted;
  r.phase = moving_ ? phase_ : MotionPhase::idle;
  r.velocity_mps = filter_.state().velocity_mps();
  if (status != PredictionStatus::available) return r;
  if (ended_) {
    r.endpoint_m = rest_position_m_;
    r.end_time_s = rest_time_s_;
    r.sub_movements = frozen_.size() + (current_fitted_ ? 1 : 0);
    return r;
  }
  // What the fits say remains of the reach, from where the hand is now: a fit's start point is the
  // least certain of its parameters (the onset is blurred by tremor, corrections overlap), and
  // taking the rest from the hand lets none of that error stay in the endpoint as the reach ends.
  // Past the fitted end nothing remains: a reach still going on there is a correction too slow or
  // small to be a sub-movement, and the endpoint is where the hand is.
  r.endpoint_m = frozen_.goal_m() + (current_fitted_ ? current_.displacement_m : Eigen::Vector3d::Zero());
  r.end_time_s = std::max(frozen_.end_s(), current_fitted_ ? current_.start_s + current_.duration_s : 0.0);
  if (moving_) {
    const Eigen::Vector3d fitted_now = base_at(last_time_s_).position_m + current_at(last_time_s_).position_m;
    r.endpoint_m += filter_.state().position_m() - fitted_now;
    r.end_time_s = std::max(r.end_time_s, last_time_s_);
  }
  r.from_predicted_peak = current_early_ && phase_ == MotionPhase::accelerating;
  r.sub_movements = frozen_.size() + (current_fitted_ ? 1 : 0);
  return r;
}

}  // namespace leadtime::intent
