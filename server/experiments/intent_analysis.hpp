#pragma once

// The thesis's analyses of operator intent over recorded catching trials
// (§4.4–4.7; design "Experiments", metrics). Pure functions over trials
// already loaded (analysis_report.hpp loads them and writes the JSON):
//   per trial — the hand's tangential speed, the multi-MJ fit and its first
//   component (Table 4.1), the relative inaccuracy R (eq. 4.5), the
//   improvement factor K (eq. 4.4), the prediction errors after a fraction α
//   of the first MJ (Figs. 4.17–4.18) and the on-line predictor's replay
//   (Figs. 4.14, 4.16);
//   per study — Table 4.1 per subject, K and R per system, the proportion
//   of predictions outside 6 cm before impact and the prediction time gain
//   (Fig. 4.14), the median deviation of the prediction and of the hand
//   from the catch position (Fig. 4.15), the classification against every trial's ball path
//   (Fig. 4.16) and the catch rates (Tables 4.2–4.3).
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
#include <string>
#include <unordered_map>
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
  double min_component_fraction = 0.25;  // the first MJ: the earliest with at least this share of the largest peak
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

struct Stats {
  std::size_t n = 0;
  double mean = 0.0;
  double sd = 0.0;  // sample standard deviation (n − 1); 0 for n < 2
};
[[nodiscard]] Stats stats_of(const std::vector<double>& values) noexcept;
// Linear interpolation between order statistics; p in [0, 1]; values non-empty.
[[nodiscard]] double quantile(std::vector<double> values, double p);

struct Rate {
  std::size_t caught = 0;
  std::size_t throws = 0;
};

// Table 4.1's row.
struct SubjectMotion {
  std::string subject_code;
  bool total = false;  // the row over all subjects
  Stats duration_s;
  Stats extent_m;
  Rate catches;
};

struct SystemSummary {
  std::string system;
  bool total = false;  // the row over all systems
  Stats k_peak;
  Stats k_detection;
  double k_peak_above_25 = 0.0;  // share of K at the first prediction > 0.25
  double k_peak_above_50 = 0.0;
  Stats r;
  Rate catches;
};

// Figs. 4.14–4.15: one point of the time axis.
struct OutsidePoint {
  double before_impact_s = 0.0;
  std::size_t trials = 0;  // with samples that far back
  std::size_t outside_predicted = 0;
  std::size_t outside_hand = 0;
  double median_predicted_m = 0.0;  // Fig. 4.15: the median deviation from the catch position (trials > 0)
  double median_hand_m = 0.0;
};

// Fig. 4.16: one (time, threshold) cell.
struct ClassificationCell {
  double threshold_m = 0.0;
  std::size_t false_positives = 0;  // another trial's ball path within the threshold
  std::size_t other_pairs = 0;
  std::size_t false_negatives = 0;  // the trial's own ball path beyond the threshold
  std::size_t own = 0;
};
struct ClassificationCurve {
  double before_impact_s = 0.0;
  std::vector<ClassificationCell> cells;
};

// Figs. 4.17–4.18: means over trials at one α.
struct AlphaMeans {
  double alpha = 0.0;
  std::size_t trials = 0;
  std::size_t mj_trials = 0;  // with an MJ prediction by then
  double mj_m = 0.0, zeroth_m = 0.0, first_m = 0.0, second_m = 0.0;
};

struct StudyAnalysis {
  std::vector<TrialAnalysis> trials;
  std::vector<SubjectMotion> table_4_1;  // first-MJ duration and extent per subject, then the total
  std::vector<SystemSummary> systems;    // K, R, catches per system, then the total
  std::vector<OutsidePoint> fig_4_14;   // with Fig. 4.15's medians
  std::vector<double> time_gains_s;      // per trial with both times (Fig. 4.14's gain)
  std::vector<ClassificationCurve> fig_4_16;
  // Fig. 4.17 per subject (to the first MJ's end), Fig. 4.18 per system (to the catch position), each
  // in the order first seen; Fig. 4.18's last entry is over all trials, keyed "" .
  std::vector<std::pair<std::string, std::vector<AlphaMeans>>> fig_4_17;
  std::vector<std::pair<std::string, std::vector<AlphaMeans>>> fig_4_18;
  // Tables 4.2–4.3: per system, and per subject × system ({subject, system}).
  std::vector<std::pair<std::string, Rate>> catch_by_system;
  std::vector<std::pair<std::pair<std::string, std::string>, Rate>> catch_by_subject_system;
};

// The analyses of trials already analysed, by trial id, for one set of
// parameters (analysis_worker.hpp keeps one across requests). An entry is
// used only while its trial's recording is as it was when analysed — the
// same subject, system, outcome, input, numbers of samples and last samples —
// so a trial recorded further or redone is analysed again. Past `limit`
// trials it starts again empty.
class TrialAnalysisCache {
 public:
  explicit TrialAnalysisCache(std::size_t limit = 20000) : limit_(limit) {}
  [[nodiscard]] const TrialAnalysis* find(const RecordedTrial& trial) const;
  void store(const RecordedTrial& trial, const TrialAnalysis& analysis);
  [[nodiscard]] std::size_t size() const noexcept { return entries_.size(); }
  [[nodiscard]] std::uint64_t hits() const noexcept { return hits_; }
  [[nodiscard]] std::uint64_t misses() const noexcept { return misses_; }

  // Which of its recording a cached analysis was made from.
  struct Recording {
    std::int64_t subject_id = 0;
    std::string system;
    std::optional<bool> caught;
    bool xr_input = false;
    std::size_t hand_samples = 0;
    std::size_t ball_points = 0;
    double last_hand_s = 0.0;
    Eigen::Vector3d last_hand_m = Eigen::Vector3d::Zero();
    double last_ball_s = 0.0;
    bool operator==(const Recording&) const = default;
  };

 private:
  struct Entry {
    Recording recording;
    TrialAnalysis analysis;
  };
  std::size_t limit_;
  std::unordered_map<std::int64_t, Entry> entries_;
  mutable std::uint64_t hits_ = 0;
  mutable std::uint64_t misses_ = 0;
};

// `cache`, when given, supplies the analyses of trials it holds and keeps
// those it did not.
[[nodiscard]] StudyAnalysis analyze_study(const std::vector<RecordedTrial>& trials, const AnalysisParams& params,
                                          TrialAnalysisCache* cache = nullptr);

}  // namespace leadtime::server::experiments
