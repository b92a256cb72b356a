#include "server/intent/mj_fit.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <string>

#include "shared/core/error.hpp"

namespace leadtime::intent {

namespace {

double bell(double tau) noexcept {
  return mj_shape_rate(tau) / mj_peak_speed_factor;
}
double bell_slope(double tau) noexcept {
  return mj_shape_accel(tau) / mj_peak_speed_factor;
}

void sort_by_start(std::vector<SpeedComponent>& c) {
  std::sort(c.begin(), c.end(), [](const SpeedComponent& a, const SpeedComponent& b) { return a.start_s < b.start_s; });
}

// A component within the options' bounds: positive, and no longer than the
// bound (a reach begun before the samples may peak before them).
bool valid(const SpeedComponent& c, const SpeedFitOptions& options) {
  return std::isfinite(c.start_s) && std::isfinite(c.end_s) && std::isfinite(c.peak_speed_mps) &&
         c.duration_s() >= options.min_duration_s && c.duration_s() <= options.max_duration_s &&
         c.peak_speed_mps >= 0.0;
}

}  // namespace

double speed_profile_mps(std::span<const SpeedComponent> components, double t_s) noexcept {
  double v = 0.0;
  for (const SpeedComponent& c : components) v += c.peak_speed_mps * bell((t_s - c.start_s) / c.duration_s());
  return v;
}

std::vector<SpeedComponent> initial_guess(std::span<const double> times_s, std::span<const double> speeds_mps,
                                          std::size_t count) {
  if (times_s.size() != speeds_mps.size() || times_s.size() < 3)
    throw Error("MJ fit: times and speeds must have the same length, at least 3");
  std::vector<double> rest(speeds_mps.begin(), speeds_mps.end());
  std::vector<SpeedComponent> guesses;
  // The bell is above half its height for 0.541 of its duration.
  constexpr double half_width_fraction = 0.5412;
  for (std::size_t k = 0; k < count; ++k) {
    const auto peak = static_cast<std::size_t>(std::max_element(rest.begin(), rest.end()) - rest.begin());
    const double height = rest[peak];
    if (!(height > 0.0)) break;
    std::size_t lo = peak, hi = peak;
    while (lo > 0 && rest[lo] > 0.5 * height) --lo;
    while (hi + 1 < rest.size() && rest[hi] > 0.5 * height) ++hi;
    const double duration = std::max(0.05, (times_s[hi] - times_s[lo]) / half_width_fraction);
    const SpeedComponent c{times_s[peak] - 0.5 * duration, times_s[peak] + 0.5 * duration, height};
    guesses.push_back(c);
    for (std::size_t i = 0; i < rest.size(); ++i)
      rest[i] -= c.peak_speed_mps * bell((times_s[i] - c.start_s) / c.duration_s());
  }
  sort_by_start(guesses);
  return guesses;
}

SpeedFit fit_speed_profile(std::span<const double> times_s, std::span<const double> speeds_mps,
                           std::vector<SpeedComponent> initial, const SpeedFitOptions& options) {
  const std::size_t m = times_s.size();
  const std::size_t n = initial.size();
  if (speeds_mps.size() != m) throw Error("MJ fit: times_s and speeds_mps differ in length");
  if (n == 0) throw Error("MJ fit: no initial components");
  if (m < 3 * n)
    throw Error("MJ fit: " + std::to_string(m) + " samples are too few for " + std::to_string(n) +
                " components (3 unknowns each)");
  if (!(options.min_duration_s > 0.0) || !(options.max_duration_s >= options.min_duration_s))
    throw Error("MJ fit: max_duration_s must be at least min_duration_s, and both positive");
  for (std::size_t k = 0; k < n; ++k) {
    SpeedComponent& c = initial[k];
    if (!(c.duration_s() > 0.0) || !std::isfinite(c.start_s + c.end_s))
      throw Error("MJ fit: initial component " + std::to_string(k) + " has no positive duration");
    // A guess too long or too short is brought within the bounds about its middle.
    const double duration = std::clamp(c.duration_s(), options.min_duration_s, options.max_duration_s);
    const double middle = 0.5 * (c.start_s + c.end_s);
    c.start_s = middle - 0.5 * duration;
    c.end_s = middle + 0.5 * duration;
    if (!valid(c, options))
      throw Error("MJ fit: initial component " + std::to_string(k) + " has a negative or non-finite peak");
  }

  const auto residuals = [&](const std::vector<SpeedComponent>& c, Eigen::VectorXd& r) {
    for (std::size_t i = 0; i < m; ++i)
      r[static_cast<Eigen::Index>(i)] = speed_profile_mps(c, times_s[i]) - speeds_mps[i];
    return r.squaredNorm();
  };
  Eigen::VectorXd r(static_cast<Eigen::Index>(m)), trial_r(static_cast<Eigen::Index>(m));
  Eigen::MatrixXd jac(static_cast<Eigen::Index>(m), static_cast<Eigen::Index>(3 * n));
  std::vector<SpeedComponent> c = std::move(initial), trial;
  double cost = residuals(c, r);
  double lambda = 1e-3;

  SpeedFit out;
  for (out.iterations = 0; out.iterations < options.max_iterations; ++out.iterations) {
    // d v/d(start, end, peak) of each component: τ = (t − s)/(e − s).
    for (std::size_t i = 0; i < m; ++i) {
      for (std::size_t k = 0; k < n; ++k) {
        const double duration = c[k].duration_s();
        const double tau = (times_s[i] - c[k].start_s) / duration;
        const double slope = c[k].peak_speed_mps * bell_slope(tau) / duration;
        const auto row = static_cast<Eigen::Index>(i);
        const auto col = static_cast<Eigen::Index>(3 * k);
        jac(row, col) = slope * (tau - 1.0);
        jac(row, col + 1) = -slope * tau;
        jac(row, col + 2) = bell(tau);
      }
    }
    const Eigen::MatrixXd jtj = jac.transpose() * jac;
    const Eigen::VectorXd jtr = jac.transpose() * r;
    bool improved = false;
    for (int attempt = 0; attempt < 20 && !improved; ++attempt) {
      Eigen::MatrixXd damped = jtj;
      damped.diagonal() += lambda * (jtj.diagonal().array() + 1e-12).matrix();
      const Eigen::VectorXd step = damped.ldlt().solve(-jtr);
      trial = c;
      bool ok = step.allFinite();
      for (std::size_t k = 0; k < n && ok; ++k) {
        trial[k].start_s += step[static_cast<Eigen::Index>(3 * k)];
        trial[k].end_s += step[static_cast<Eigen::Index>(3 * k + 1)];
        trial[k].peak_speed_mps += step[static_cast<Eigen::Index>(3 * k + 2)];
        ok = valid(trial[k], options);
      }
      const double trial_cost = ok ? residuals(trial, trial_r) : cost;
      if (ok && trial_cost < cost) {
        improved = true;
        const double gain = (cost - trial_cost) / std::max(cost, 1e-300);
        c = trial;
        r = trial_r;
        cost = trial_cost;
        lambda = std::max(lambda / 3.0, 1e-12);
        if (gain < options.relative_tolerance) out.converged = true;
      } else {
        lambda *= 4.0;
      }
    }
    if (!improved) out.converged = true;  // no step lowers the cost: a minimum
    if (out.converged) break;
  }
  sort_by_start(c);
  out.components = std::move(c);
  out.rms_residual_mps = std::sqrt(cost / static_cast<double>(m));
  return out;
}

const SpeedComponent& first_mj(const SpeedFit& fit, double min_peak_fraction) {
  if (fit.components.empty()) throw Error("MJ fit: no components");
  if (!(min_peak_fraction >= 0.0 && min_peak_fraction <= 1.0))
    throw Error("first MJ: the share of the largest peak must be in [0, 1]");
  double largest = 0.0;
  for (const SpeedComponent& c : fit.components) largest = std::max(largest, c.peak_speed_mps);
  const SpeedComponent* first = nullptr;  // the largest always qualifies
  for (const SpeedComponent& c : fit.components) {
    if (c.peak_speed_mps < min_peak_fraction * largest) continue;
    if (first == nullptr || c.start_s + c.end_s < first->start_s + first->end_s) first = &c;  // the earlier peak
  }
  return *first;
}

double improvement_factor(double distance_to_end_m, double prediction_error_m) {
  if (!(distance_to_end_m > 0.0)) throw Error("improvement factor: the distance to the end point must be > 0");
  return (distance_to_end_m - prediction_error_m) / distance_to_end_m;
}

double relative_inaccuracy(double closest_distance_m, double initial_distance_m) {
  if (!(initial_distance_m > 0.0)) throw Error("relative inaccuracy: the initial distance must be > 0");
  return closest_distance_m / initial_distance_m;
}

Eigen::Vector3d position_at(std::span<const HandSample> samples, double t_s) {
  if (samples.empty()) throw Error("position at a time: no samples");
  const auto it =
      std::lower_bound(samples.begin(), samples.end(), t_s, [](const HandSample& s, double t) { return s.time_s < t; });
  if (it == samples.begin()) return it->position_m;
  if (it == samples.end()) return samples.back().position_m;
  const HandSample& b = *it;
  const HandSample& a = *(it - 1);
  const double f = (t_s - a.time_s) / (b.time_s - a.time_s);
  return a.position_m + f * (b.position_m - a.position_m);
}

ExtrapolationErrors extrapolation_errors(std::span<const HandSample> samples, const SpeedComponent& first, double alpha,
                                         const EndpointPredictorParams& predictor_params) {
  if (samples.size() < 2) throw Error("extrapolation errors: at least 2 samples needed");
  const Eigen::Vector3d truth = position_at(samples, first.end_s);
  return extrapolation_sweep(samples, first, std::span(&alpha, 1), std::span(&truth, 1), predictor_params)[0][0];
}

std::vector<std::vector<ExtrapolationErrors>> extrapolation_sweep(std::span<const HandSample> samples,
                                                                 const SpeedComponent& first,
                                                                 std::span<const double> alphas,
                                                                 std::span<const Eigen::Vector3d> references_m,
                                                                 const EndpointPredictorParams& predictor_params) {
  if (samples.size() < 2) throw Error("extrapolation errors: at least 2 samples needed");
  for (std::size_t k = 0; k < alphas.size(); ++k) {
    if (!(alphas[k] > 0.0 && alphas[k] <= 1.0)) throw Error("extrapolation errors: alpha must be in (0, 1]");
    if (k > 0 && !(alphas[k] > alphas[k - 1])) throw Error("extrapolation errors: alphas must increase");
  }
  if (first.start_s < samples.front().time_s || first.end_s > samples.back().time_s || !(first.duration_s() > 0.0))
    throw Error("extrapolation errors: the first MJ must lie within the samples' time span");

  // One replay: the predictor and the hand as they stand at each α's time.
  EndpointPredictor predictor(predictor_params);
  EndpointPrediction last;
  Eigen::Vector3d hand = samples.front().position_m;
  std::size_t next = 0;
  std::vector<std::vector<ExtrapolationErrors>> out;
  const auto take = [&](double alpha) {
    const double left_s = first.end_s - (first.start_s + alpha * first.duration_s());
    const HandState& st = predictor.filter_state();
    const Eigen::Vector3d first_order = hand + st.velocity_mps() * left_s;
    const Eigen::Vector3d second_order = first_order + 0.5 * st.acceleration_mps2() * left_s * left_s;
    std::vector<ExtrapolationErrors> row;
    for (const Eigen::Vector3d& truth : references_m) {
      ExtrapolationErrors e;
      e.mj_available = last.available();
      e.mj_m = e.mj_available ? (last.endpoint_m - truth).norm() : 0.0;
      e.zeroth_m = (hand - truth).norm();
      e.first_m = (first_order - truth).norm();
      e.second_m = (second_order - truth).norm();
      row.push_back(e);
    }
    out.push_back(std::move(row));
  };
  for (const HandSample& s : samples) {
    while (next < alphas.size() && s.time_s > first.start_s + alphas[next] * first.duration_s()) take(alphas[next++]);
    if (next == alphas.size()) break;
    last = predictor.update(s);
    hand = s.position_m;
  }
  while (next < alphas.size()) take(alphas[next++]);
  return out;
}

}  // namespace leadtime::intent
