#include "server/experiments/intent_analysis.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <span>

#include "shared/core/error.hpp"

namespace leadtime::server::experiments {

using intent::HandSample;
using intent::position_at;
using intent::TimedPoint;

namespace {

std::string format(const char* pattern, double a, double b = 0.0, double c = 0.0, double d = 0.0) {
  char text[256];
  std::snprintf(text, sizeof text, pattern, a, b, c, d);
  return text;
}

// The on-line predictor's output after each sample, for the replay.
struct Replayed {
  double time_s;
  bool available;
  bool before_peak;  // made from the filter's forecast of the peak, before it came
  Eigen::Vector3d endpoint_m;
  double end_time_s;
};

std::vector<Replayed> replay(std::span<const HandSample> hand, const intent::EndpointPredictorParams& params) {
  intent::EndpointPredictor predictor(params);
  std::vector<Replayed> out;
  out.reserve(hand.size());
  for (const HandSample& s : hand) {
    const intent::EndpointPrediction p = predictor.update(s);
    out.push_back({s.time_s, p.available(), p.from_predicted_peak, p.endpoint_m, p.end_time_s});
  }
  return out;
}

// What the prediction says at t: the endpoint of the newest prediction, or
// the hand's position while there is none (as system B sends it); empty
// before the first sample.
std::optional<Eigen::Vector3d> predicted_at(std::span<const HandSample> hand, const std::vector<Replayed>& r,
                                            double t_s) {
  if (r.empty() || t_s < r.front().time_s) return std::nullopt;
  const auto it = std::upper_bound(r.begin(), r.end(), t_s, [](double t, const Replayed& x) { return t < x.time_s; });
  const Replayed& last = *(it - 1);
  if (last.available) return last.endpoint_m;
  return position_at(hand, t_s);
}

// Eq. 4.4 for the prediction p: the end point is the hand at the predicted end time.
ImprovementAt improvement_at(std::span<const HandSample> hand, const Replayed& p, double impact_s,
                             double min_distance_m) {
  const Eigen::Vector3d end = position_at(hand, p.end_time_s);
  ImprovementAt k;
  k.at_s = p.time_s;
  k.before_impact_s = impact_s - p.time_s;
  k.distance_m = (position_at(hand, p.time_s) - end).norm();
  k.prediction_error_m = (p.endpoint_m - end).norm();
  if (k.distance_m >= min_distance_m) k.k = intent::improvement_factor(k.distance_m, k.prediction_error_m);
  return k;
}

void fit_speed(TrialAnalysis& a, const AnalysisParams& params) {
  if (a.speeds_mps.size() < 3 * params.components) {
    a.fit_missing = "too few speed samples to fit: " + std::to_string(a.speeds_mps.size()) + ", at least " +
                    std::to_string(3 * params.components) + " needed";
    return;
  }
  if (a.peak_speed_mps < params.min_reach_speed_mps) {
    a.fit_missing = format("no reach to fit: the hand's speed peaked at %.3f m/s, below %.2f m/s", a.peak_speed_mps,
                           params.min_reach_speed_mps);
    return;
  }
  try {
    std::optional<intent::SpeedFit> best;
    for (std::size_t n = 1; n <= params.components; ++n) {
      if (best && best->rms_residual_mps <= params.good_fit_fraction * a.peak_speed_mps) break;
      // Starts: the peaks one after another, and (overlapping sub-movements merge into one hump)
      // the previous fit with its last component split into an earlier and a later half.
      std::vector<std::vector<intent::SpeedComponent>> starts{intent::initial_guess(a.speed_times_s, a.speeds_mps, n)};
      if (best && best->components.size() + 1 == n) {
        for (const double share : {0.5, 0.7}) {
          std::vector<intent::SpeedComponent> split = best->components;
          const intent::SpeedComponent last = split.back();
          const double t = last.duration_s();
          split.back() = {last.start_s, last.start_s + share * t + 0.2 * t, last.peak_speed_mps * share};
          split.push_back({last.start_s + share * t - 0.2 * t, last.end_s, last.peak_speed_mps * (1.0 - share)});
          starts.push_back(std::move(split));
        }
      }
      std::optional<intent::SpeedFit> fit;
      for (auto& start : starts) {
        if (start.size() < n) continue;
        intent::SpeedFitOptions options;
        options.max_duration_s = params.max_component_s;
        intent::SpeedFit f = intent::fit_speed_profile(a.speed_times_s, a.speeds_mps, std::move(start), options);
        if (!fit || f.rms_residual_mps < fit->rms_residual_mps) fit = std::move(f);
      }
      if (!fit) break;
      if (!best || fit->rms_residual_mps < params.extra_component_gain * best->rms_residual_mps) best = std::move(fit);
      else break;
    }
    if (!best) {
      a.fit_missing = "no speed peak to start the fit from";
      return;
    }
    const intent::SpeedFit& fit = *best;
    a.components = fit.components;
    a.fit_rms_mps = fit.rms_residual_mps;
    a.first = intent::first_mj(fit, params.min_component_fraction);
  } catch (const Error& e) {
    a.components.clear();
    a.fit_missing = e.what();
  }
}

void alpha_errors(TrialAnalysis& a, std::span<const HandSample> hand, const AnalysisParams& params,
                  const intent::EndpointPredictorParams& predictor) {
  if (!a.first || a.first->start_s < hand.front().time_s || a.first->end_s > hand.back().time_s) return;
  const std::array<Eigen::Vector3d, 2> references{position_at(hand, a.first->end_s), a.catch_position_m};
  const auto errors = intent::extrapolation_sweep(hand, *a.first, params.alphas, references, predictor);
  for (std::size_t i = 0; i < params.alphas.size(); ++i)
    a.alpha_errors.push_back({params.alphas[i], errors[i][0], errors[i][1]});
}

void improvements(TrialAnalysis& a, std::span<const HandSample> hand, std::span<const TimedPoint> ball,
                  const std::vector<Replayed>& r, const AnalysisParams& params) {
  for (const Replayed& p : r) {
    if (p.time_s < a.go_s || p.time_s > a.impact_s || !p.available) continue;
    if (!a.k_peak && !p.before_peak) a.k_peak = improvement_at(hand, p, a.impact_s, params.min_distance_m);
    const auto near = intent::closest_approach(ball, p.endpoint_m, p.time_s);
    if (!a.k_detection && near.valid && near.distance_m <= params.intent.threshold_m) {
      a.k_detection = improvement_at(hand, p, a.impact_s, params.min_distance_m);
      a.detection_remaining_ball_m = near.remaining_distance_m;
    }
    if (a.k_peak && a.k_detection) break;
  }
  if (!a.k_peak) a.k_missing = "the on-line predictor made no prediction at a speed peak between go and impact";
}

// How long before impact a series came within the radius and stayed: the
// longest run of "inside" from impact back; empty if outside at impact.
std::optional<double> within_for(const std::vector<std::optional<bool>>& outside, double step_s) {
  if (outside.empty() || !outside[0].has_value() || *outside[0]) return std::nullopt;
  std::size_t i = 0;
  while (i + 1 < outside.size() && outside[i + 1].has_value() && !*outside[i + 1]) ++i;
  return static_cast<double>(i) * step_s;
}

void outside_radius(TrialAnalysis& a, std::span<const HandSample> hand, const std::vector<Replayed>& r,
                    const AnalysisParams& params) {
  const auto steps = static_cast<std::size_t>(std::lround(params.before_impact_max_s / params.before_impact_step_s));
  for (std::size_t i = 0; i <= steps; ++i) {
    const double t = a.impact_s - static_cast<double>(i) * params.before_impact_step_s;
    const auto predicted = predicted_at(hand, r, t);
    if (!predicted) {
      a.deviation_predicted_m.emplace_back();
      a.deviation_hand_m.emplace_back();
      a.outside_predicted.emplace_back();
      a.outside_hand.emplace_back();
      continue;
    }
    const double from_prediction = (*predicted - a.catch_position_m).norm();
    const double from_hand = (position_at(hand, t) - a.catch_position_m).norm();
    a.deviation_predicted_m.emplace_back(from_prediction);
    a.deviation_hand_m.emplace_back(from_hand);
    a.outside_predicted.emplace_back(from_prediction > params.outside_radius_m);
    a.outside_hand.emplace_back(from_hand > params.outside_radius_m);
  }
  bool inside = (position_at(hand, a.go_s) - a.catch_position_m).norm() <= params.outside_radius_m;
  for (const HandSample& s : hand) {
    if (s.time_s >= a.go_s && s.time_s <= a.impact_s)
      inside = inside && (s.position_m - a.catch_position_m).norm() <= params.outside_radius_m;
  }
  a.within_radius_throughout = inside;
  a.within_predicted_s = within_for(a.outside_predicted, params.before_impact_step_s);
  a.within_hand_s = within_for(a.outside_hand, params.before_impact_step_s);
  for (const double before : params.classification_times_s)
    a.endpoint_before_impact.push_back(predicted_at(hand, r, a.impact_s - before));
}

}  // namespace

double distance_to_path(std::span<const TimedPoint> ball, const Eigen::Vector3d& p) noexcept {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 1; i < ball.size(); ++i) {
    const Eigen::Vector3d a = ball[i - 1].position_m;
    const Eigen::Vector3d d = ball[i].position_m - a;
    const double len2 = d.squaredNorm();
    const double f = len2 > 0.0 ? std::clamp((p - a).dot(d) / len2, 0.0, 1.0) : 0.0;
    best = std::min(best, (p - a - f * d).squaredNorm());
  }
  return std::sqrt(best);
}

void validate(const AnalysisParams& p) {
  const auto positive = [](double v, const char* field) {
    if (!(v > 0.0) || !std::isfinite(v)) throw Error(std::string("analysis parameters: ") + field + " must be > 0");
  };
  positive(p.speed_step_s, "speed_step_s");
  positive(p.outside_radius_m, "outside_radius_m");
  positive(p.before_impact_step_s, "before_impact_step_s");
  positive(p.before_impact_max_s, "before_impact_max_s");
  positive(p.threshold_step_m, "threshold_step_m");
  positive(p.threshold_max_m, "threshold_max_m");
  positive(p.max_component_s, "max_component_s");
  if (p.speed_half_window_steps < 1) throw Error("analysis parameters: speed_half_window_steps must be ≥ 1");
  if (p.components < 1) throw Error("analysis parameters: components must be ≥ 1");
  if (!(p.extra_component_gain > 0.0 && p.extra_component_gain <= 1.0))
    throw Error("analysis parameters: extra_component_gain must be in (0, 1]");
  if (!(p.good_fit_fraction >= 0.0)) throw Error("analysis parameters: good_fit_fraction must be ≥ 0");
  if (!(p.min_component_fraction >= 0.0 && p.min_component_fraction <= 1.0))
    throw Error("analysis parameters: min_component_fraction must be in [0, 1]");
  if (p.min_hand_samples < 2) throw Error("analysis parameters: min_hand_samples must be ≥ 2");
  if (p.min_ball_points < 2) throw Error("analysis parameters: min_ball_points must be ≥ 2");
  for (std::size_t i = 0; i < p.alphas.size(); ++i) {
    if (!(p.alphas[i] > 0.0 && p.alphas[i] <= 1.0)) throw Error("analysis parameters: every alpha must be in (0, 1]");
    if (i > 0 && !(p.alphas[i] > p.alphas[i - 1])) throw Error("analysis parameters: alphas must increase");
  }
  for (const double t : p.classification_times_s)
    if (!(t >= 0.0) || !std::isfinite(t)) throw Error("analysis parameters: classification_times_s must be ≥ 0");
  intent::validate(p.predictor);
  intent::validate(p.xr_predictor);
  intent::validate(p.intent);
}

TrialAnalysis analyze_trial(const RecordedTrial& trial, const AnalysisParams& params) {
  TrialAnalysis a;
  a.trial_id = trial.trial_id;
  a.subject_id = trial.subject_id;
  a.subject_code = trial.subject_code;
  a.system = trial.system;
  a.caught = trial.caught;
  a.xr_input = trial.xr_input;
  // Usable samples only: finite, in increasing time.
  std::vector<HandSample> hand;
  hand.reserve(trial.hand.size());
  for (const HandSample& s : trial.hand) {
    if (std::isfinite(s.time_s) && s.position_m.allFinite() && (hand.empty() || s.time_s > hand.back().time_s))
      hand.push_back(s);
  }
  std::vector<TimedPoint> ball;
  for (const TimedPoint& b : trial.ball) {
    if (std::isfinite(b.time_s) && b.position_m.allFinite() && (ball.empty() || b.time_s > ball.back().time_s))
      ball.push_back(b);
  }
  a.hand_samples = hand.size();
  a.ball_points = ball.size();
  if (!trial.caught) {
    a.skipped = "no throw outcome";
    return a;
  }
  if (hand.size() < params.min_hand_samples) {
    a.skipped = std::to_string(hand.size()) + " usable operator targets in the trial, at least " +
                std::to_string(params.min_hand_samples) + " needed";
    return a;
  }
  if (ball.size() < params.min_ball_points) {
    a.skipped = std::to_string(ball.size()) + " ball estimates in flight for the throw, at least " +
                std::to_string(params.min_ball_points) + " needed";
    return a;
  }
  a.go_s = ball.front().time_s;

  // Impact: the ball closest to the hand, at the same time.
  double best = std::numeric_limits<double>::infinity();
  for (const TimedPoint& b : ball) {
    if (b.time_s < hand.front().time_s || b.time_s > hand.back().time_s) continue;
    const double d = (b.position_m - position_at(hand, b.time_s)).norm();
    if (d < best) {
      best = d;
      a.impact_s = b.time_s;
    }
  }
  if (!std::isfinite(best)) {
    a.skipped = format("the operator's targets (%.3f to %.3f s) do not overlap the ball's flight (%.3f to %.3f s)",
                       hand.front().time_s, hand.back().time_s, ball.front().time_s, ball.back().time_s);
    return a;
  }
  a.impact_distance_m = best;
  a.catch_position_m = position_at(hand, a.impact_s);

  // The tangential speed on a regular grid, by central differences.
  const double lo = std::max(hand.front().time_s, a.go_s - params.before_go_s);
  const double hi = std::min(hand.back().time_s, a.impact_s + params.after_impact_s);
  std::vector<Eigen::Vector3d> grid;
  for (double t = lo; t <= hi + 1e-9; t += params.speed_step_s) grid.push_back(position_at(hand, t));
  const auto w = static_cast<std::size_t>(params.speed_half_window_steps);
  for (std::size_t k = w; k + w < grid.size(); ++k) {
    const double v = (grid[k + w] - grid[k - w]).norm() / (2.0 * static_cast<double>(w) * params.speed_step_s);
    a.speed_times_s.push_back(lo + static_cast<double>(k) * params.speed_step_s);
    a.speeds_mps.push_back(v);
    a.peak_speed_mps = std::max(a.peak_speed_mps, v);
  }

  // R (eq. 4.5).
  a.initial_distance_m = distance_to_path(ball, position_at(hand, a.go_s));
  a.closest_distance_m = std::min(a.initial_distance_m, distance_to_path(ball, a.catch_position_m));
  for (const HandSample& s : hand) {
    if (s.time_s >= a.go_s && s.time_s <= a.impact_s)
      a.closest_distance_m = std::min(a.closest_distance_m, distance_to_path(ball, s.position_m));
  }
  if (a.initial_distance_m >= params.min_distance_m) {
    a.r = intent::relative_inaccuracy(a.closest_distance_m, a.initial_distance_m);
  } else {
    a.r_missing = format("the hand started %.3f m from the ball's path, under %.2f m: no reach was needed",
                         a.initial_distance_m, params.min_distance_m);
  }

  fit_speed(a, params);
  const intent::EndpointPredictorParams& predictor = trial.xr_input ? params.xr_predictor : params.predictor;
  alpha_errors(a, hand, params, predictor);
  const std::vector<Replayed> r = replay(hand, predictor);
  improvements(a, hand, ball, r, params);
  outside_radius(a, hand, r, params);
  return a;
}

}  // namespace leadtime::server::experiments
