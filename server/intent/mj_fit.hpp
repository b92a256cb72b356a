#pragma once

// Off-line analysis of recorded reaches (thesis §4.5.1, §4.6.1; docs/analyses.md): a sum of MJ speed profiles fitted to a hand's
// tangential speed by Gauss–Newton (Levenberg–Marquardt damped), with each
// component's start, end and peak speed free; the first MJ's duration and
// extent; the improvement factor K (eq. 4.4) and the relative inaccuracy R
// (eq. 4.5); and the error of predicting the first MJ's end from a fraction
// α of it — the MJ predictor against zeroth-, first- and second-order
// extrapolation (thesis Fig. 4.17). Not for the haptic loop: it allocates.
//
// Units: seconds, metres, metres per second.

#include <cstddef>
#include <limits>
#include <span>
#include <vector>

#include "server/intent/endpoint_predictor.hpp"
#include "server/intent/minimum_jerk.hpp"

namespace leadtime::intent {

// One MJ component of a tangential speed profile.
struct SpeedComponent {
  double start_s = 0.0;
  double end_s = 0.0;
  double peak_speed_mps = 0.0;

  [[nodiscard]] double duration_s() const noexcept { return end_s - start_s; }
  // The distance covered: peak·T/1.875.
  [[nodiscard]] double extent_m() const noexcept { return peak_speed_mps * duration_s() / mj_peak_speed_factor; }
};

// Σ of the components' bell-shaped profiles at t_s.
[[nodiscard]] double speed_profile_mps(std::span<const SpeedComponent> components, double t_s) noexcept;

// Starting guesses for count components: the highest remaining peak, its
// duration from the width at half height, subtracted, and again. Ordered
// by start.
[[nodiscard]] std::vector<SpeedComponent> initial_guess(std::span<const double> times_s,
                                                        std::span<const double> speeds_mps, std::size_t count);

struct SpeedFitOptions {
  int max_iterations = 200;
  double relative_tolerance = 1e-10;  // stop when the cost improves less than this fraction
  double min_duration_s = 0.02;
  // No component longer: without a bound a slow drift under the reaches is
  // fitted as one bell thousands of seconds wide.
  double max_duration_s = std::numeric_limits<double>::infinity();
};

struct SpeedFit {
  std::vector<SpeedComponent> components;  // ordered by start
  double rms_residual_mps = 0.0;
  int iterations = 0;
  bool converged = false;
};

// Every component's duration stays within the options' bounds; a guess
// outside them is brought in about its middle.
// Throws leadtime::Error when times and speeds differ in length, there are
// fewer samples than 3 per component, or a guess is not a valid component.
[[nodiscard]] SpeedFit fit_speed_profile(std::span<const double> times_s, std::span<const double> speeds_mps,
                                         std::vector<SpeedComponent> initial, const SpeedFitOptions& options = {});

// The first MJ of a fit: of its components peaking at least min_peak_fraction
// of the largest peak, the one whose peak comes first. A long, low component
// a fit lays under a reach and its correction starts earlier than the reach
// but peaks after it, and is no sub-movement of its own. Throws
// leadtime::Error for an empty fit or a fraction outside [0, 1].
[[nodiscard]] const SpeedComponent& first_mj(const SpeedFit& fit, double min_peak_fraction = 0.0);

// Eq. 4.4: K = (d − d_pred)/d, d the distance from the hand to the end
// point when predicting, d_pred from the prediction to it. 1 is perfect,
// 0 no better than the hand's position, negative worse. d must be > 0.
[[nodiscard]] double improvement_factor(double distance_to_end_m, double prediction_error_m);
// Eq. 4.5: R = d_c/d_i, the closest distance to the ball trajectory over
// the initial distance. d_i must be > 0.
[[nodiscard]] double relative_inaccuracy(double closest_distance_m, double initial_distance_m);

// The hand at t_s, interpolated linearly between samples in time order (the
// first or last sample outside their span); throws leadtime::Error for none.
[[nodiscard]] Eigen::Vector3d position_at(std::span<const HandSample> samples, double t_s);

// Predicting the hand's position at the first MJ's end from the samples up
// to start + α·duration.
struct ExtrapolationErrors {
  bool mj_available = false;  // the predictor had a prediction at that time
  double mj_m = 0.0;          // the endpoint predictor's endpoint
  double zeroth_m = 0.0;      // the hand's position then
  double first_m = 0.0;       // + velocity × time left
  double second_m = 0.0;      // + ½ acceleration × (time left)²
};

// Samples in time order; throws leadtime::Error for fewer than 2 samples,
// α outside (0, 1], or a component outside the samples' time span.
[[nodiscard]] ExtrapolationErrors extrapolation_errors(std::span<const HandSample> samples, const SpeedComponent& first,
                                                       double alpha, const EndpointPredictorParams& predictor = {});
// The same for every α of `alphas` (increasing), measured from each of
// references_m (thesis Fig. 4.18: also the hand where the ball was caught
// or passed), in one replay of the predictor: [α][reference]. The time
// left is the first MJ's end − (start + α·duration) for every reference.
[[nodiscard]] std::vector<std::vector<ExtrapolationErrors>> extrapolation_sweep(
    std::span<const HandSample> samples, const SpeedComponent& first, std::span<const double> alphas,
    std::span<const Eigen::Vector3d> references_m, const EndpointPredictorParams& predictor = {});

}  // namespace leadtime::intent
