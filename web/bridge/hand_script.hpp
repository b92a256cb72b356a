#pragma once

// Where the simulated operator's hand wants the handle to be, as a function
// of time: waypoints joined by minimum-jerk moves (thesis eq. 4.3, the way
// people move), so the anchor's position and velocity are smooth.
//
// Built-in scripts (device coordinates, metres, from the workspace centre):
//   idle          hold still at the centre.
//   push-forward  one 1 s move 4 cm forward (+y), then hold.
//   drive-square  loop of 22 s: 3 cm forward, then four times "straight 3 s,
//                 ease 2 cm right for a 1 s turn, back to straight", then home.
//   catch-reach   loop of 8 s: quick 0.4 s reaches to four corners of a 3D
//                 box (±5 cm x, +4 cm y, ±3 cm z), back to the centre after each.
// A waypoint file has one `t x y z` per line (seconds from the start; metres),
// times strictly increasing; '#' starts a comment. The last point is held.

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace leadtime::bridge {

struct Waypoint {
  double time_s = 0.0;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
};

struct AnchorSample {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();
};

class HandScript {
 public:
  // Throws leadtime::Error naming `name` when the waypoints are empty, out of
  // order, non-finite or farther than 1 m from the centre; a looping script
  // must start at t = 0 and end where it started.
  HandScript(std::string name, std::vector<Waypoint> waypoints, bool loop);

  // A built-in script; throws leadtime::Error listing the names for any other.
  [[nodiscard]] static HandScript builtin(std::string_view name);
  [[nodiscard]] static const std::vector<std::string>& builtin_names();
  // Parses waypoint text; errors name `source` and the line.
  [[nodiscard]] static HandScript parse(std::string_view text, const std::string& source);
  [[nodiscard]] static HandScript load_file(const std::filesystem::path& file);
  // A built-in name, else a waypoint file; the error names `flag`.
  [[nodiscard]] static HandScript resolve(const std::string& name_or_file, std::string_view flag);

  // The anchor at `t_s` seconds after the script started. Before the first
  // waypoint: held at it. After the last: held there, or wrapped if looping.
  [[nodiscard]] AnchorSample at(double t_s) const noexcept;

  [[nodiscard]] const std::string& name() const noexcept { return name_; }
  [[nodiscard]] const std::vector<Waypoint>& waypoints() const noexcept { return waypoints_; }
  [[nodiscard]] bool loops() const noexcept { return loop_; }

 private:
  std::string name_;
  std::vector<Waypoint> waypoints_;
  bool loop_ = false;
};

}  // namespace leadtime::bridge
