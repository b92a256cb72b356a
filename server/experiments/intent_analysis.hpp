#pragma once

// The thesis's analyses of operator intent over one recorded catching trial
// (§4.4–4.7; docs/analyses.md). Pure functions over trials already loaded
// (analysis_report.hpp loads them and writes the JSON): the hand's
// tangential speed, the multi-MJ fit and its first component (Table 4.1),
// the relative inaccuracy R (eq. 4.5), the improvement factor K (eq. 4.4),
// the prediction errors after a fraction α of the first MJ (Figs.
// 4.17–4.18) and the on-line predictor's replay (Figs. 4.14, 4.16). What a
// study makes of them, per subject and system, is study_analysis.hpp.
//
// "The hand" is the can's rim at the operator's targets (the point the
// on-line detection compares with the ball's path), placed at the time the
// target acts (received + τv). Times are seconds from the trial's start;
// positions metres in the catching room's frame.
//
// Definitions (each as the thesis uses it, made exact):
//   go        the ball's first in-flight estimate of the trial's throw;
//   impact    the instant the ball comes closest to the hand (both at the
//             same time), where it is caught or passes; the hand there is
//             the catch position;
//   R         d_c / d_i: d_c the closest distance of the hand's path from go
//             to impact to the ball's path, d_i the hand's distance to the
//             ball's path at go ("initial": when the throw began);
//   K         (d − d_pred) / d at the predictor's first prediction after go
//             made once a speed peak was seen (§4.4.2's instant; the earlier
//             ones from the peak's forecast are left out) and at the replayed detection
//             (the first prediction within the intent threshold of the
//             ball's path still to come): d from the hand then, d_pred from
//             the prediction, both to the hand at the predicted end time.

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "server/intent/endpoint_predictor.hpp"
#include "server/intent/intent_detector.hpp"
#include "server/intent/mj_fit.hpp"

namespace leadtime::server::experiments {

// One catching trial as recorded.
struct RecordedTrial {
  std::int64_t trial_id = 0;
  std::int64_t subject_id = 0;
  std::string subject_code;
  std::string system;
  std::optional<bool> caught;                // empty: no throw outcome
  std::vector<intent::HandSample> hand;      // in time order
  std::vector<intent::TimedPoint> ball;      // the throw's estimates in flight, in time order
  bool xr_input = false;                     // most of the hand samples came from an XR controller
};

struct AnalysisParams {
  std::size_t min_hand_samples = 10;
  std::size_t min_ball_points = 3;
  double speed_step_s = 0.01;            // the hand's path resampled this often for its speed
  int speed_half_window_steps = 2;       // central difference over ± this many steps
  double before_go_s = 0.10;             // the speed fit's window: go − this …
  double after_impact_s = 0.20;          // … impact + this
  // MJ components: one, and more (up to this many; two find the first well, thesis §4.5.1) only while
  // the fit's RMS residual is above good_fit_fraction of the peak speed and each more cuts it to below
  // extra_component_gain of what it was.
  std::size_t components = 2;
  double good_fit_fraction = 0.03;
  double extra_component_gain = 0.7;
  double min_component_fraction = 0.25;  // the first MJ: the earliest peak of those with this share of the largest
  double max_component_s = 1.5;          // no component longer (Table 4.1's first MJs: 0.29–0.39 s)
  double min_reach_speed_mps = 0.10;     // below this peak speed there is no reach to fit
  double min_distance_m = 0.01;          // d_i, d below this: R, K undefined (no motion needed)
  std::vector<double> alphas{0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0};
  double outside_radius_m = 0.06;        // Fig. 4.14
  double before_impact_max_s = 0.60;     // Fig. 4.14's time axis: impact − this … impact
  double before_impact_step_s = 0.005;
  std::vector<double> classification_times_s{0.0, 0.1, 0.2, 0.3};  // Fig. 4.16, before impact
  double threshold_max_m = 0.30;         // Fig. 4.16's thresholds: step … max
  double threshold_step_m = 0.01;
  // The replays use the predictor the session's operator-intent stage used
  // for the trial's input (server/session/assistance.hpp).
  intent::EndpointPredictorParams predictor;
  intent::EndpointPredictorParams xr_predictor = intent::EndpointPredictorParams::for_xr_controller();
  intent::IntentParams intent;           // the detection threshold K is taken at
};

// Throws leadtime::Error naming the field at fault.
void validate(const AnalysisParams& params);

struct ImprovementAt {
  double at_s = 0.0;              // when the prediction was made
  double before_impact_s = 0.0;
  double distance_m = 0.0;        // d: the hand then to the end point
  double prediction_error_m = 0.0;  // d_pred: the prediction to the end point
  std::optional<double> k;        // empty when d < min_distance_m
};

struct AlphaErrors {
  double alpha = 0.0;
  intent::ExtrapolationErrors to_first_end;  // Fig. 4.17: to the hand at the first MJ's end
  intent::ExtrapolationErrors to_impact;     // Fig. 4.18: to the catch position
};

struct TrialAnalysis {
  std::int64_t trial_id = 0;
  std::int64_t subject_id = 0;
  std::string subject_code;
  std::string system;
  std::optional<bool> caught;
  std::string skipped;  // non-empty: why nothing below was computed

  std::size_t hand_samples = 0;
  std::size_t ball_points = 0;
  bool xr_input = false;  // replayed with the XR controller's predictor
  double go_s = 0.0;
  double impact_s = 0.0;
  Eigen::Vector3d catch_position_m = Eigen::Vector3d::Zero();
  double impact_distance_m = 0.0;  // ball to hand at impact

  // The tangential speed, resampled (speed_step_s).
  std::vector<double> speed_times_s;
  std::vector<double> speeds_mps;
  double peak_speed_mps = 0.0;

  // R (eq. 4.5).
  double initial_distance_m = 0.0;  // d_i
  double closest_distance_m = 0.0;  // d_c
  std::optional<double> r;
  std::string r_missing;

  // The multi-MJ fit.
  std::vector<intent::SpeedComponent> components;
  std::optional<intent::SpeedComponent> first;
  double fit_rms_mps = 0.0;
  std::string fit_missing;

  // K (eq. 4.4).
  std::optional<ImprovementAt> k_peak;
  std::optional<ImprovementAt> k_detection;
  std::optional<double> detection_remaining_ball_m;  // at the replayed detection
  std::string k_missing;

  // Figs. 4.17–4.18 (empty without a first MJ inside the samples).
  std::vector<AlphaErrors> alpha_errors;

  // Figs. 4.14–4.15 on params.before_impact grid (index i: i·step before
  // impact); empty entries where the hand's samples do not reach back that far.
  std::vector<std::optional<double>> deviation_predicted_m;  // the prediction to the catch position
  std::vector<std::optional<double>> deviation_hand_m;       // the hand to the catch position
  std::vector<std::optional<bool>> outside_predicted;
  std::vector<std::optional<bool>> outside_hand;
  bool within_radius_throughout = false;  // left out of Figs. 4.14–4.15, as the thesis did
  std::optional<double> within_predicted_s;  // how long before impact each came within 6 cm for good
  std::optional<double> within_hand_s;

  // Fig. 4.16: the predicted endpoint (the hand's position while there is
  // none) at each classification time before impact; empty if before the samples.
  std::vector<std::optional<Eigen::Vector3d>> endpoint_before_impact;
};

[[nodiscard]] TrialAnalysis analyze_trial(const RecordedTrial& trial, const AnalysisParams& params);

// The closest distance from a point to the whole of a ball path (the
// polyline; Fig. 4.16 asks this for every pair of trials, so squared
// distances, one root at the end).
[[nodiscard]] double distance_to_path(std::span<const intent::TimedPoint> ball, const Eigen::Vector3d& p) noexcept;

}  // namespace leadtime::server::experiments
