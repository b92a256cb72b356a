#include "robot_agent/catching/launcher.hpp"

#include <charconv>
#include <cmath>
#include <numbers>
#include <sstream>

#include "shared/core/error.hpp"
#include "shared/core/text_lines.hpp"

namespace leadtime::agent {

namespace {

constexpr std::string_view pattern_magic = "leadtime-throws";
constexpr double deg = std::numbers::pi / 180.0;

std::string quoted(std::string_view w) {
  return "'" + std::string(w) + "'";
}

std::string number_text(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

}  // namespace

void validate(const LauncherParams& p) {
  const auto check = [](bool ok, const char* what) {
    if (!ok) throw Error(std::string("launcher: ") + what);
  };
  check(p.muzzle_m.allFinite() && std::isfinite(p.heading_deg), "muzzle_m and heading_deg must be finite");
  check(std::isfinite(p.max_pan_deg) && p.max_pan_deg > 0.0 && p.max_pan_deg <= 90.0,
        "max_pan_deg must be in (0, 90]");
  check(std::isfinite(p.min_tilt_deg) && std::isfinite(p.max_tilt_deg) && p.min_tilt_deg < p.max_tilt_deg &&
            p.min_tilt_deg >= -30.0 && p.max_tilt_deg <= 80.0,
        "min_tilt_deg < max_tilt_deg, both within [-30, 80]");
  check(std::isfinite(p.min_speed_mps) && std::isfinite(p.max_speed_mps) && 0.0 < p.min_speed_mps &&
            p.min_speed_mps < p.max_speed_mps,
        "0 < min_speed_mps < max_speed_mps");
  check(p.pan_sigma_deg >= 0.0 && p.tilt_sigma_deg >= 0.0 && p.speed_sigma_fraction >= 0.0 &&
            p.speed_sigma_fraction < 0.2,
        "the scatter (pan_sigma_deg, tilt_sigma_deg, speed_sigma_fraction) must be ≥ 0 (speed below 0.2)");
}

std::vector<LauncherSetting> parse_throw_pattern(std::string_view text, std::string_view source,
                                                 const LauncherParams& params) {
  std::vector<LauncherSetting> out;
  std::size_t line_no = 0;
  std::size_t at = 0;
  const auto fail = [&](const std::string& reason) {
    throw Error(std::string(source) + ":" + std::to_string(line_no) + ": " + reason);
  };
  while (at < text.size() || line_no == 0) {
    const std::size_t end = std::min(text.find('\n', at), text.size());
    const auto words = split_words(text.substr(at, end - at));
    at = end + 1;
    ++line_no;
    if (line_no == 1) {
      if (words.size() != 2 || words[0] != pattern_magic || words[1] != "1") {
        fail("expected 'leadtime-throws 1' on the first line: this is not a throw pattern");
      }
      continue;
    }
    if (words.empty()) continue;
    if (words[0] != "throw") fail("unknown keyword " + quoted(words[0]) + " (expected throw)");
    const char* names[] = {"pan_deg", "tilt_deg", "speed_mps"};
    if (words.size() < 4) fail("throw: missing " + std::string(names[words.size() - 1]));
    if (words.size() > 4) fail("throw: unexpected " + quoted(words[4]) + " after speed_mps");
    double values[3];
    for (int k = 0; k < 3; ++k) {
      const std::string_view w = words[static_cast<std::size_t>(k) + 1];
      const auto [ptr, ec] = std::from_chars(w.data(), w.data() + w.size(), values[k]);
      if (ec != std::errc() || ptr != w.data() + w.size() || !std::isfinite(values[k])) {
        fail("throw: " + std::string(names[k]) + " " + quoted(w) + " is not a finite number");
      }
    }
    LauncherSetting s{values[0], values[1], values[2], line_no};
    if (std::abs(s.pan_deg) > params.max_pan_deg) {
      fail("throw: pan_deg " + number_text(s.pan_deg) + " is outside the launcher's ±" +
           number_text(params.max_pan_deg) + "°");
    }
    if (s.tilt_deg < params.min_tilt_deg || s.tilt_deg > params.max_tilt_deg) {
      fail("throw: tilt_deg " + number_text(s.tilt_deg) + " is outside the launcher's " +
           number_text(params.min_tilt_deg) + "…" + number_text(params.max_tilt_deg) + "°");
    }
    if (s.speed_mps < params.min_speed_mps || s.speed_mps > params.max_speed_mps) {
      fail("throw: speed_mps " + number_text(s.speed_mps) + " is outside the launcher's " +
           number_text(params.min_speed_mps) + "…" + number_text(params.max_speed_mps) + " m/s");
    }
    out.push_back(s);
  }
  if (out.empty()) fail("the pattern has no throw lines");
  return out;
}

std::vector<LauncherSetting> load_throw_pattern(const std::filesystem::path& file, const LauncherParams& params) {
  return parse_throw_pattern(read_text_file(file, "throw pattern"), file.string(), params);
}

Launcher::Launcher(LauncherParams params, unsigned seed) : params_(params), rng_(seed) {
  validate(params_);
}

models::BallState Launcher::exact(const LauncherSetting& s) const noexcept {
  const double azimuth = (params_.heading_deg + s.pan_deg) * deg;
  const double elevation = s.tilt_deg * deg;
  models::BallState ball;
  ball.position_m = params_.muzzle_m;
  ball.velocity_mps = s.speed_mps * Eigen::Vector3d(std::cos(elevation) * std::cos(azimuth),
                                                    std::cos(elevation) * std::sin(azimuth), std::sin(elevation));
  return ball;
}

models::BallState Launcher::fire(const LauncherSetting& s) {
  std::normal_distribution<double> unit(0.0, 1.0);
  LauncherSetting scattered = s;
  scattered.pan_deg += params_.pan_sigma_deg * unit(rng_);
  scattered.tilt_deg += params_.tilt_sigma_deg * unit(rng_);
  scattered.speed_mps *= 1.0 + params_.speed_sigma_fraction * unit(rng_);
  return exact(scattered);
}

}  // namespace leadtime::agent
