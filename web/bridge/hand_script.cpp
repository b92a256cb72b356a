#include "web/bridge/hand_script.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "shared/core/error.hpp"

namespace leadtime::bridge {
namespace {

constexpr double max_offset_m = 1.0;  // a hand does not reach farther; catches cm/m mix-ups

std::string join(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

std::string format_number(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

std::vector<Waypoint> drive_square() {
  const Eigen::Vector3d straight(0.0, 0.03, 0.0);
  const Eigen::Vector3d turning(0.02, 0.03, 0.0);
  std::vector<Waypoint> w{{0.0, Eigen::Vector3d::Zero()}, {1.0, straight}};
  for (int side = 0; side < 4; ++side) {
    const double start_s = 1.0 + 5.0 * side;
    w.push_back({start_s + 3.0, straight});
    w.push_back({start_s + 3.5, turning});
    w.push_back({start_s + 4.5, turning});
    w.push_back({start_s + 5.0, straight});
  }
  w.push_back({22.0, Eigen::Vector3d::Zero()});
  return w;
}

std::vector<Waypoint> catch_reach() {
  const Eigen::Vector3d corners[] = {{0.05, 0.04, 0.03}, {-0.05, 0.04, 0.03}, {-0.05, 0.04, -0.03}, {0.05, 0.04, -0.03}};
  std::vector<Waypoint> w{{0.0, Eigen::Vector3d::Zero()}};
  for (int i = 0; i < 4; ++i) {
    const double start_s = 2.0 * i;
    w.push_back({start_s + 0.5, Eigen::Vector3d::Zero()});
    w.push_back({start_s + 0.9, corners[i]});
    w.push_back({start_s + 1.3, corners[i]});
    w.push_back({start_s + 1.7, Eigen::Vector3d::Zero()});
  }
  w.push_back({8.0, Eigen::Vector3d::Zero()});
  return w;
}

}  // namespace

HandScript::HandScript(std::string name, std::vector<Waypoint> waypoints, bool loop)
    : name_(std::move(name)), waypoints_(std::move(waypoints)), loop_(loop) {
  if (waypoints_.empty()) throw Error("hand script '" + name_ + "': no waypoints");
  for (std::size_t i = 0; i < waypoints_.size(); ++i) {
    const Waypoint& w = waypoints_[i];
    if (!std::isfinite(w.time_s) || !w.position_m.allFinite()) {
      throw Error("hand script '" + name_ + "': waypoint " + std::to_string(i + 1) + " is not finite");
    }
    if (w.time_s < 0.0) throw Error("hand script '" + name_ + "': waypoint " + std::to_string(i + 1) + " before t = 0");
    if (i > 0 && !(w.time_s > waypoints_[i - 1].time_s)) {
      throw Error("hand script '" + name_ + "': waypoint " + std::to_string(i + 1) + " at " +
                  format_number(w.time_s) + " s is not after the previous one");
    }
    if (w.position_m.cwiseAbs().maxCoeff() > max_offset_m) {
      throw Error("hand script '" + name_ + "': waypoint " + std::to_string(i + 1) +
                  " is more than 1 m from the centre (positions are in metres)");
    }
  }
  if (loop_) {
    if (waypoints_.front().time_s != 0.0 || waypoints_.size() < 2 ||
        (waypoints_.front().position_m - waypoints_.back().position_m).norm() > 1e-12) {
      throw Error("hand script '" + name_ + "': a looping script starts at t = 0 and ends where it started");
    }
  }
}

const std::vector<std::string>& HandScript::builtin_names() {
  static const std::vector<std::string> names{"drive-square", "push-forward", "catch-reach", "idle"};
  return names;
}

HandScript HandScript::builtin(std::string_view name) {
  if (name == "idle") return HandScript("idle", {{0.0, Eigen::Vector3d::Zero()}}, false);
  if (name == "push-forward") {
    return HandScript("push-forward", {{0.0, Eigen::Vector3d::Zero()}, {1.0, Eigen::Vector3d(0.0, 0.04, 0.0)}}, false);
  }
  if (name == "drive-square") return HandScript("drive-square", drive_square(), true);
  if (name == "catch-reach") return HandScript("catch-reach", catch_reach(), true);
  throw Error("no built-in hand script '" + std::string(name) + "' (built in: " + join(builtin_names()) + ")");
}

HandScript HandScript::parse(std::string_view text, const std::string& source) {
  std::vector<Waypoint> waypoints;
  std::istringstream lines{std::string(text)};
  std::string line;
  int number = 0;
  while (std::getline(lines, line)) {
    ++number;
    const std::string where = source + ":" + std::to_string(number) + ": ";
    if (const auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;  // blank or comment
    std::istringstream fields(line);
    Waypoint w;
    std::string extra;
    if (!(fields >> w.time_s >> w.position_m.x() >> w.position_m.y() >> w.position_m.z()) || (fields >> extra)) {
      throw Error(where + "expected four numbers 't x y z' (seconds, metres), got '" + line + "'");
    }
    if (!std::isfinite(w.time_s) || !w.position_m.allFinite()) throw Error(where + "numbers must be finite");
    if (w.time_s < 0.0) throw Error(where + "time " + format_number(w.time_s) + " s is negative");
    if (!waypoints.empty() && !(w.time_s > waypoints.back().time_s)) {
      throw Error(where + "time " + format_number(w.time_s) + " s is not after the previous waypoint's " +
                  format_number(waypoints.back().time_s) + " s");
    }
    if (w.position_m.cwiseAbs().maxCoeff() > max_offset_m) {
      throw Error(where + "position is more than 1 m from the centre (positions are in metres)");
    }
    waypoints.push_back(w);
  }
  if (waypoints.empty()) throw Error(source + ": no waypoints (expected lines of 't x y z')");
  return HandScript(source, std::move(waypoints), false);
}

HandScript HandScript::load_file(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw Error("cannot read hand script file '" + file.string() + "'");
  std::ostringstream text;
  text << in.rdbuf();
  return parse(text.str(), file.string());
}

HandScript HandScript::resolve(const std::string& name_or_file, std::string_view flag) {
  const auto& names = builtin_names();
  if (std::find(names.begin(), names.end(), name_or_file) != names.end()) return builtin(name_or_file);
  std::error_code ec;
  if (!std::filesystem::is_regular_file(name_or_file, ec)) {
    throw Error(std::string(flag) + " '" + name_or_file + "': neither a built-in script (" + join(names) +
                ") nor a readable waypoint file");
  }
  return load_file(name_or_file);
}

AnchorSample HandScript::at(double t_s) const noexcept {
  const Waypoint& first = waypoints_.front();
  const Waypoint& last = waypoints_.back();
  if (loop_ && t_s > last.time_s) t_s = std::fmod(t_s, last.time_s);
  if (!(t_s > first.time_s)) return {first.position_m, Eigen::Vector3d::Zero()};
  if (t_s >= last.time_s) return {last.position_m, Eigen::Vector3d::Zero()};
  // The first waypoint later than t_s; the segment runs from the one before it.
  const auto next = std::upper_bound(waypoints_.begin(), waypoints_.end(), t_s,
                                     [](double t, const Waypoint& w) { return t < w.time_s; });
  const Waypoint& a = *(next - 1);
  const Waypoint& b = *next;
  const double duration_s = b.time_s - a.time_s;
  const double tau = (t_s - a.time_s) / duration_s;
  // Minimum-jerk profile: s = 10τ³ − 15τ⁴ + 6τ⁵, zero velocity and acceleration at both ends.
  const double s = tau * tau * tau * (10.0 - 15.0 * tau + 6.0 * tau * tau);
  const double ds_dtau = 30.0 * tau * tau * (1.0 - tau) * (1.0 - tau);
  const Eigen::Vector3d step_m = b.position_m - a.position_m;
  return {a.position_m + s * step_m, (ds_dtau / duration_s) * step_m};
}

}  // namespace leadtime::bridge
