#pragma once

// A seeded model of a human catcher's hand, for testing and benchmarking the
// intent models without subjects (thesis §2.4.1, §4.1.1, §4.4):
//   - after "go", a reaction time;
//   - a first minimum-jerk reach towards the catch point as perceived, off
//     by a perception error (for a novice sometimes mirrored sideways: the
//     wrong first direction, as in thesis Fig. 4.11b);
//   - zero or more corrective sub-movements towards the true point, each
//     superposed on the previous goal (Flash–Henis) and started at least
//     100 ms after the previous one (Milner);
//   - physiological tremor (8–12 Hz, sub-millimetre to millimetre) and the
//     device's sensor noise, sampled at a given rate (1 kHz haptic device,
//     72–90 Hz XR controller).
// Expert defaults give one dominant MJ component timed to end near the
// ball's arrival; novices are slower, err more and correct more.
//
// Units: metres, seconds from "go" (the sample times are go_s + k/rate).

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "server/intent/endpoint_predictor.hpp"
#include "server/intent/minimum_jerk.hpp"

namespace leadtime::intent {

enum class Skill : std::uint8_t { novice, intermediate, expert };

struct SyntheticOperatorParams {
  // Reaction after "go" [s]: normal, at least min_reaction_s.
  double reaction_mean_s = 0.20;
  double reaction_sigma_s = 0.03;
  double min_reaction_s = 0.10;
  // First reach duration [s] = base + per_m·distance (Fitts-like), times
  // (1 + N(0, σ)); shortened, not below min_duration_s, to end before the
  // ball arrives when the operator started late.
  double duration_base_s = 0.25;
  double duration_per_m_s = 0.35;
  double duration_sigma_fraction = 0.08;
  double min_duration_s = 0.15;
  // Timing: a catcher does not start as soon as they can, but so that the
  // first reach ends end_before_arrival before the ball arrives (normal,
  // σ below) — unless the reaction time makes them later than that.
  double end_before_arrival_mean_s = 0.03;
  double end_before_arrival_sigma_s = 0.04;
  // Error of the perceived catch point, σ per axis [m].
  double perception_sigma_m = 0.007;
  // Chance that the first reach goes the wrong way sideways (its y and z
  // displacement mirrored).
  double wrong_direction_probability = 0.0;
  // Corrections: while the goal is off the true point by more than
  // correction_threshold_m and fewer than max_corrections were made, a new
  // sub-movement starts spacing [min, max] after the previous one's start
  // (min ≥ 0.1 s) towards the true point, missing it by σ = residual
  // fraction × the error it corrects, per axis; none starts after arrival.
  std::size_t max_corrections = 1;
  double correction_threshold_m = 0.012;
  double correction_spacing_min_s = 0.12;
  double correction_spacing_max_s = 0.20;
  double correction_duration_s = 0.18;  // ×(1 ± 10 %)
  double correction_residual_fraction = 0.2;
  // Tremor: a sinusoid per axis, random phase, frequency in [min, max] Hz.
  double tremor_amplitude_m = 0.0003;
  double tremor_min_hz = 8.0;
  double tremor_max_hz = 12.0;
  // White sensor noise, σ per axis per sample [m].
  double sensor_noise_m = 0.0002;

  // Defaults per skill (expert = the defaults above).
  [[nodiscard]] static SyntheticOperatorParams for_skill(Skill skill) noexcept;
};

// Throws leadtime::Error naming the field at fault.
void validate(const SyntheticOperatorParams& params);

struct ThrowCue {
  Eigen::Vector3d hand_start_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d catch_point_m = Eigen::Vector3d::Zero();  // where the ball can be caught
  double go_s = 0.0;                                        // the "go" (throw detected)
  double arrival_s = 0.8;                                   // the ball at the catch point, after go
};

struct SyntheticReach {
  std::vector<HandSample> samples;                              // from go_s for the recording's duration
  MinimumJerkSum motion;                                        // the hand's true motion (no tremor, no noise)
  double reaction_s = 0.0;                                      // the reaction time drawn: the earliest start − go
  double start_s = 0.0;                                         // when the first reach starts (≥ go + reaction)
  Eigen::Vector3d perceived_point_m = Eigen::Vector3d::Zero();  // the first reach's goal
  bool wrong_direction = false;
};

// Same params, cue, rate and seed: the same reach, sample for sample.
// Throws leadtime::Error for invalid params, rate or duration.
[[nodiscard]] SyntheticReach synthesize_reach(const SyntheticOperatorParams& params, const ThrowCue& cue,
                                              double sample_rate_hz, double recording_s, std::uint64_t seed);

}  // namespace leadtime::intent
