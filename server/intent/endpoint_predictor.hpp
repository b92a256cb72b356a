#pragma once

// On-line prediction of where and when the operator's reach will end
// (thesis §4.4.2). Fed one hand sample at a time — every haptic cycle
// (1 kHz) or at an XR controller's rate (72–90 Hz) — it
//   - estimates velocity, acceleration and jerk with HandFilter;
//   - detects the onset of a movement and the peak of its tangential speed,
//     and, from the filter, predicts when the peak will come, so a first
//     (less accurate) prediction is made just before it;
//   - at the (predicted) peak, fits symmetric MJ speed profiles of
//     increasing duration around it to the filtered speed and keeps the best,
//     which gives the sub-movement's start and end times; then, per axis,
//     least squares on the positions for the two remaining free parameters
//     (position and extent, i.e. peak speed). The fit is refined as the
//     deceleration goes on;
//   - after a prediction, a new rise of the speed left unexplained by the
//     sub-movements found so far starts a corrective sub-movement, fitted
//     the same way to that residual; its displacement adds to the previous
//     goal (Flash–Henis superposition, MinimumJerkSum);
//   - once the hand has come to rest after a reach, the endpoint is where it
//     stopped, until the next reach begins;
//   - the endpoint is where the hand is now plus what the fits say remains
//     of the reach (their goal less where they put the hand now), so a
//     misfitted start point does not stay in it: it comes onto the hand as
//     each sub-movement ends, and a reach still going on past the fitted end
//     (a correction too slow or too small to be a sub-movement) is followed
//     where the hand is.
//
// update() is noexcept, never allocates, locks or waits: the sample history
// and the fit's workspace are fixed-capacity buffers sized at construction.
// A sample that is not usable (time not increasing, a non-finite position,
// a position outside the workspace or a jump no hand can make) is refused,
// and the result says so; it never reaches the filter.
//
// Units: seconds on the caller's steady clock, metres.

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "server/intent/hand_filter.hpp"
#include "server/intent/minimum_jerk.hpp"

namespace leadtime::intent {

struct HandSample {
  double time_s = 0.0;  // steady clock
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
};

enum class MotionPhase : std::uint8_t { idle, accelerating, decelerating };

enum class PredictionStatus : std::uint8_t {
  available,
  too_few_samples,      // the filter has not settled since the start or a restart
  no_movement,          // at rest, no reach seen yet
  before_peak,          // moving, the speed's peak is not yet near enough for a fit
  time_not_increasing,  // refused: time stamp not after the previous accepted one
  position_not_finite,  // refused: NaN or infinite coordinate
  position_absurd,      // refused: outside the workspace, or a jump faster than a hand
};

[[nodiscard]] const char* to_string(PredictionStatus status) noexcept;
[[nodiscard]] const char* to_string(MotionPhase phase) noexcept;

struct EndpointPrediction {
  PredictionStatus status = PredictionStatus::too_few_samples;
  MotionPhase phase = MotionPhase::idle;
  bool sample_accepted = false;
  Eigen::Vector3d endpoint_m = Eigen::Vector3d::Zero();    // valid when available()
  double end_time_s = 0.0;                                 // when the reach will end; valid when available()
  bool from_predicted_peak = false;                        // made before the current sub-movement's peak was seen
  std::size_t sub_movements = 0;                           // MJ components summed into the endpoint
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();  // the filter's, after this sample

  [[nodiscard]] bool available() const noexcept { return status == PredictionStatus::available; }
};

struct EndpointPredictorParams {
  HandFilterParams filter;
  std::size_t history_capacity = 2048;  // samples kept for the fits (2 s at 1 kHz)
  std::size_t fit_sample_limit = 64;    // the fits decimate to at most this many samples
  std::size_t settle_samples = 8;       // accepted samples before anything is said
  double max_gap_s = 0.25;              // a longer silence restarts the filter

  // Refusal of absurd samples.
  double workspace_radius_m = 5.0;  // |position| beyond this is refused
  double max_hand_speed_mps = 8.0;  // a jump faster than this (plus the tolerance) is refused
  double jump_tolerance_m = 0.05;
  std::size_t restart_after_jumps = 20;  // that many jumps in a row: the device was moved, start over there

  // Movement detection (on the filtered speed).
  double onset_speed_mps = 0.08;
  double onset_confirm_s = 0.015;    // the speed must stay above onset this long
  double pre_onset_s = 0.15;         // history before the onset that the fits see
  double peak_drop_fraction = 0.03;  // the peak is confirmed once the speed fell this far below its maximum
  double min_peak_speed_mps = 0.15;  // a smaller bump is not a sub-movement
  double rest_speed_mps = 0.04;
  double rest_time_s = 0.12;  // below rest speed this long: the movement is over
  // The speed thresholds are raised to this many σ of the filter's velocity
  // noise (onset, corrections; rest at ¾ of it) when that is larger.
  double noise_speed_factor = 4.0;

  // Prediction before the peak, when the filter puts the peak this close
  // (its constant-jerk extrapolation says later than the truth: 80 ms
  // predicted is about 50 ms to go on a typical reach).
  double early_prediction_lead_s = 0.08;

  // The duration search of the symmetric MJ speed fit.
  double min_duration_s = 0.10;
  double max_duration_s = 1.20;
  double refit_interval_s = 0.01;  // the fit is refined this often while decelerating
  double peak_search_s = 0.04;     // after the peak, its time is refined within ± this

  // Corrective sub-movements: a residual speed this large, at least this
  // long after the previous sub-movement's peak (Milner: ≥ 100 ms apart).
  double correction_onset_speed_mps = 0.12;
  double min_submovement_spacing_s = 0.10;

  // A fit whose goal is farther than this from the hand is not offered.
  double max_prediction_reach_m = 1.5;

  // The defaults are for a haptic device sampled every cycle (1 kHz,
  // 0.3 mm). An XR controller (72–90 Hz, about 1.5 mm of jitter) needs the
  // filter to trust each of its fewer samples more, or the peak and the
  // prediction come late: 1.5 mm and a snap PSD of 3·10⁷.
  [[nodiscard]] static EndpointPredictorParams for_xr_controller() noexcept;
};

// Throws leadtime::Error naming the field at fault.
void validate(const EndpointPredictorParams& params);

class EndpointPredictor {
 public:
  explicit EndpointPredictor(const EndpointPredictorParams& params = {});  // validates, allocates

  [[nodiscard]] EndpointPrediction update(const HandSample& sample) noexcept;
  // Forgets everything (the next sample starts the filter).
  void reset() noexcept;

  // The sub-movements found so far, on the start point the first fit found
  // (no components before the first fit).
  [[nodiscard]] MinimumJerkSum model() const noexcept;
  [[nodiscard]] const HandState& filter_state() const noexcept { return filter_.state(); }
  [[nodiscard]] const EndpointPredictorParams& params() const noexcept { return params_; }

 private:
  struct Stored {
    double time_s;
    Eigen::Vector3d position_m;
    Eigen::Vector3d velocity_mps;
  };
  struct FitPoint {
    double time_s;
    double speed_mps;            // residual tangential speed
    Eigen::Vector3d position_m;  // residual position
  };

  [[nodiscard]] PredictionStatus check(const HandSample& sample) noexcept;
  void store(const HandSample& sample) noexcept;
  void track_movement(double t_s) noexcept;
  void begin_sub_movement(double onset_s) noexcept;
  // Fits the current sub-movement with its peak at peak_s (refined when
  // free_peak); false if no plausible fit came out (the previous one stays).
  bool fit(double peak_s, bool free_peak) noexcept;
  [[nodiscard]] KinematicPoint base_at(double t_s) const noexcept;  // the frozen sub-movements
  // The current sub-movement's part, from zero (nothing before its first fit).
  [[nodiscard]] KinematicPoint current_at(double t_s) const noexcept;
  [[nodiscard]] EndpointPrediction result(PredictionStatus status, bool accepted) const noexcept;

  EndpointPredictorParams params_;
  HandFilter filter_;
  std::vector<Stored> history_;       // ring, history_capacity
  std::vector<FitPoint> fit_points_;  // workspace, fit_sample_limit
  std::size_t head_ = 0;              // next slot
  std::size_t stored_ = 0;
  std::size_t accepted_since_start_ = 0;
  std::size_t jumps_in_a_row_ = 0;
  double last_time_s_ = 0.0;
  Eigen::Vector3d last_position_m_ = Eigen::Vector3d::Zero();

  // The movement.
  bool moving_ = false;
  bool has_model_ = false;  // a fit was made in this movement
  bool ended_ = false;      // the movement came to rest; the endpoint is where it stopped
  Eigen::Vector3d rest_position_m_ = Eigen::Vector3d::Zero();
  double rest_time_s_ = 0.0;
  MinimumJerkSum frozen_;  // sub-movements before the current one, on the fitted start point
  MinimumJerkSum::Component current_{};
  bool current_fitted_ = false;
  bool current_early_ = false;
  MotionPhase phase_ = MotionPhase::idle;
  double above_onset_since_s_ = -1.0;  // < 0: not above
  double below_rest_since_s_ = -1.0;
  double window_begin_s_ = 0.0;
  double sub_onset_s_ = 0.0;
  double peak_speed_mps_ = 0.0;
  double peak_time_s_ = 0.0;
  double last_fit_s_ = -1.0;
  double speed_mps_ = 0.0;  // residual, this sample
};

}  // namespace leadtime::intent
