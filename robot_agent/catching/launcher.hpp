#pragma once

// The ball launcher of the catching site (thesis §4.0.1, ch. 4's
// experiments): pan, tilt and exit speed, with the scatter of a real
// machine — the thesis's launcher put balls within about ±10 cm of the aim
// point at the arm. A throw pattern is a file of launcher settings, one
// per throw (format below); the scheduler triggers throws one by one.
//
// Pattern file:
//   leadtime-throws 1
//   # comment
//   throw PAN_DEG TILT_DEG SPEED_MPS
// PAN_DEG turns the barrel left of the launcher's heading (counter-
// clockwise seen from above: facing the arm along −x, left is −y),
// TILT_DEG raises it above the horizontal. Each line is
// checked against the launcher's range and refused as "file:line: reason".

#include <cstddef>
#include <filesystem>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include "shared/models/ballistics.hpp"

namespace leadtime::agent {

struct LauncherSetting {
  double pan_deg = 0.0;
  double tilt_deg = 0.0;
  double speed_mps = 0.0;
  std::size_t line = 0;  // in its pattern file
};

struct LauncherParams {
  // Where the ball leaves the barrel, and the way the launcher faces at pan
  // 0 (the catching room's launcher stands 5 m from the arm, facing it).
  Eigen::Vector3d muzzle_m = Eigen::Vector3d(4.7, 0.0, 1.15);
  double heading_deg = 180.0;
  // The range a setting must lie in.
  double max_pan_deg = 20.0;
  double min_tilt_deg = 0.0;
  double max_tilt_deg = 60.0;
  double min_speed_mps = 3.0;
  double max_speed_mps = 12.0;
  // Scatter per throw (standard deviations): at 5 m, 0.4° in pan and tilt
  // and 0.6 % in speed put about 95 % of the balls within ±10 cm of the aim.
  double pan_sigma_deg = 0.4;
  double tilt_sigma_deg = 0.4;
  double speed_sigma_fraction = 0.006;
};

// Throws leadtime::Error naming the field for an empty or inverted range or
// a negative scatter.
void validate(const LauncherParams& params);

// Reads a pattern; every fault is "source:line: reason".
[[nodiscard]] std::vector<LauncherSetting> parse_throw_pattern(std::string_view text, std::string_view source,
                                                               const LauncherParams& params);
[[nodiscard]] std::vector<LauncherSetting> load_throw_pattern(const std::filesystem::path& file,
                                                              const LauncherParams& params);

class Launcher {
 public:
  Launcher(LauncherParams params, unsigned seed);  // validates

  // The ball as it leaves the barrel for this setting, with the launcher's
  // scatter (`exact` without it).
  [[nodiscard]] models::BallState fire(const LauncherSetting& setting);
  [[nodiscard]] models::BallState exact(const LauncherSetting& setting) const noexcept;

  [[nodiscard]] const LauncherParams& params() const noexcept { return params_; }

 private:
  LauncherParams params_;
  std::mt19937_64 rng_;
};

}  // namespace leadtime::agent
