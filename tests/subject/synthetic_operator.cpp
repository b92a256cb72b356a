#include "tests/subject/synthetic_operator.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <string>

#include "shared/core/error.hpp"

namespace leadtime::intent {

namespace {

void require(bool ok, const char* field, const std::string& why) {
  if (!ok) throw Error(std::string("synthetic operator: ") + field + " " + why);
}

}  // namespace

SyntheticOperatorParams SyntheticOperatorParams::for_skill(Skill skill) noexcept {
  SyntheticOperatorParams p;  // expert
  switch (skill) {
    case Skill::expert:
      break;
    case Skill::intermediate:
      p.reaction_mean_s = 0.26;
      p.reaction_sigma_s = 0.05;
      p.duration_base_s = 0.30;
      p.duration_per_m_s = 0.45;
      p.duration_sigma_fraction = 0.12;
      p.perception_sigma_m = 0.014;
      p.correction_threshold_m = 0.02;
      p.wrong_direction_probability = 0.05;
      p.max_corrections = 2;
      p.correction_duration_s = 0.22;
      p.correction_residual_fraction = 0.3;
      p.end_before_arrival_sigma_s = 0.06;
      p.tremor_amplitude_m = 0.0006;
      break;
    case Skill::novice:
      p.reaction_mean_s = 0.32;
      p.reaction_sigma_s = 0.08;
      p.duration_base_s = 0.35;
      p.duration_per_m_s = 0.60;
      p.duration_sigma_fraction = 0.15;
      p.perception_sigma_m = 0.028;
      p.wrong_direction_probability = 0.15;
      p.max_corrections = 3;
      p.correction_spacing_max_s = 0.25;
      p.correction_duration_s = 0.25;
      p.correction_residual_fraction = 0.4;
      p.end_before_arrival_mean_s = 0.0;
      p.end_before_arrival_sigma_s = 0.08;
      p.tremor_amplitude_m = 0.001;
      break;
  }
  return p;
}

void validate(const SyntheticOperatorParams& p) {
  require(p.reaction_mean_s >= 0.0 && p.reaction_sigma_s >= 0.0, "reaction_mean_s/reaction_sigma_s", "must be ≥ 0");
  require(p.min_reaction_s >= 0.0, "min_reaction_s", "must be ≥ 0");
  require(p.duration_base_s > 0.0 && p.duration_per_m_s >= 0.0, "duration_base_s/duration_per_m_s",
          "must be > 0 and ≥ 0");
  require(p.duration_sigma_fraction >= 0.0 && p.duration_sigma_fraction < 0.5, "duration_sigma_fraction",
          "must be in [0, 0.5)");
  require(p.min_duration_s > 0.0, "min_duration_s", "must be > 0");
  require(p.end_before_arrival_sigma_s >= 0.0, "end_before_arrival_sigma_s", "must be ≥ 0");
  require(p.perception_sigma_m >= 0.0, "perception_sigma_m", "must be ≥ 0");
  require(p.wrong_direction_probability >= 0.0 && p.wrong_direction_probability <= 1.0, "wrong_direction_probability",
          "must be in [0, 1]");
  require(p.max_corrections < MinimumJerkSum::component_limit, "max_corrections",
          "must be < " + std::to_string(MinimumJerkSum::component_limit));
  require(p.correction_threshold_m >= 0.0, "correction_threshold_m", "must be ≥ 0");
  require(p.correction_spacing_min_s >= 0.1, "correction_spacing_min_s",
          "must be ≥ 0.1 s (sub-movements come ≥ 100 ms apart)");
  require(p.correction_spacing_max_s >= p.correction_spacing_min_s, "correction_spacing_max_s",
          "must be ≥ correction_spacing_min_s");
  require(p.correction_duration_s > 0.0, "correction_duration_s", "must be > 0");
  require(p.correction_residual_fraction >= 0.0, "correction_residual_fraction", "must be ≥ 0");
  require(p.tremor_amplitude_m >= 0.0, "tremor_amplitude_m", "must be ≥ 0");
  require(p.tremor_min_hz > 0.0 && p.tremor_max_hz >= p.tremor_min_hz, "tremor_min_hz/tremor_max_hz",
          "must be > 0 and max ≥ min");
  require(p.sensor_noise_m >= 0.0, "sensor_noise_m", "must be ≥ 0");
}

SyntheticReach synthesize_reach(const SyntheticOperatorParams& p, const ThrowCue& cue, double sample_rate_hz,
                                double recording_s, std::uint64_t seed) {
  validate(p);
  require(sample_rate_hz > 0.0 && sample_rate_hz <= 100000.0, "sample_rate_hz", "must be in (0, 100000]");
  require(recording_s > 0.0 && recording_s <= 60.0, "recording_s", "must be in (0, 60]");
  require(cue.hand_start_m.allFinite() && cue.catch_point_m.allFinite(), "cue", "positions must be finite");
  require(cue.arrival_s > 0.0, "cue.arrival_s", "must be > 0");

  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const auto gauss3 = [&](double sigma) -> Eigen::Vector3d {
    const double x = normal(rng), y = normal(rng), z = normal(rng);
    return Eigen::Vector3d(x, y, z) * sigma;
  };

  SyntheticReach r;
  r.motion = MinimumJerkSum(cue.hand_start_m);
  r.reaction_s = std::max(p.min_reaction_s, p.reaction_mean_s + p.reaction_sigma_s * normal(rng));

  // The first reach, to the point as perceived.
  Eigen::Vector3d perceived = cue.catch_point_m + gauss3(p.perception_sigma_m);
  r.wrong_direction = uniform(rng) < p.wrong_direction_probability;
  if (r.wrong_direction) {
    const Eigen::Vector3d d = perceived - cue.hand_start_m;
    perceived = cue.hand_start_m + Eigen::Vector3d(d.x(), -d.y(), -d.z());
  }
  r.perceived_point_m = perceived;
  const double distance = (perceived - cue.hand_start_m).norm();
  double duration = (p.duration_base_s + p.duration_per_m_s * distance) *
                    std::max(0.5, 1.0 + p.duration_sigma_fraction * normal(rng));
  duration = std::max(p.min_duration_s, std::min(duration, cue.arrival_s - r.reaction_s));
  const double end_before = p.end_before_arrival_mean_s + p.end_before_arrival_sigma_s * normal(rng);
  double start = cue.go_s + std::max(r.reaction_s, cue.arrival_s - end_before - duration);
  r.start_s = start;
  (void)r.motion.add({perceived - cue.hand_start_m, start, duration});

  // Corrections towards the true point, superposed on the goal.
  const double arrival_time = cue.go_s + cue.arrival_s;
  for (std::size_t k = 0; k < p.max_corrections; ++k) {
    const Eigen::Vector3d error = cue.catch_point_m - r.motion.goal_m();
    const double spacing =
        p.correction_spacing_min_s + (p.correction_spacing_max_s - p.correction_spacing_min_s) * uniform(rng);
    const double residual_sigma = p.correction_residual_fraction * error.norm() / std::sqrt(3.0);
    const Eigen::Vector3d miss = gauss3(residual_sigma);
    const double correction_duration = p.correction_duration_s * (0.9 + 0.2 * uniform(rng));
    if (error.norm() <= p.correction_threshold_m || start + spacing >= arrival_time) break;
    start += spacing;
    (void)r.motion.retarget(cue.catch_point_m + miss, start, correction_duration);
  }

  // Tremor and sensor noise on the samples.
  std::uniform_real_distribution<double> tremor_hz(p.tremor_min_hz, p.tremor_max_hz);
  std::uniform_real_distribution<double> phase(0.0, 2.0 * std::numbers::pi);
  Eigen::Vector3d omega = Eigen::Vector3d::Zero(), phi = Eigen::Vector3d::Zero();
  for (int i = 0; i < 3; ++i) {
    omega[i] = 2.0 * std::numbers::pi * tremor_hz(rng);
    phi[i] = phase(rng);
  }
  const auto count = static_cast<std::size_t>(std::floor(recording_s * sample_rate_hz)) + 1;
  r.samples.reserve(count);
  for (std::size_t k = 0; k < count; ++k) {
    const double t = cue.go_s + static_cast<double>(k) / sample_rate_hz;
    Eigen::Vector3d x = r.motion.evaluate(t).position_m;
    for (int i = 0; i < 3; ++i) x[i] += p.tremor_amplitude_m * std::sin(omega[i] * (t - cue.go_s) + phi[i]);
    x += gauss3(p.sensor_noise_m);
    r.samples.push_back(HandSample{t, x});
  }
  return r;
}

}  // namespace leadtime::intent
