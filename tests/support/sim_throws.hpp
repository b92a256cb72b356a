#pragma once

// Simulated throws for the vision tests and benchmark: the ball resting in
// the launcher's mouth, then a drag-free ballistic flight into the arm's
// catching window (the truth the vision is measured against; the launcher
// and drag model proper live elsewhere). Needs LEADTIME_MAPS_DIR and
// LEADTIME_CALIBRATIONS_DIR defined by the build.

#include <Eigen/Core>
#include <chrono>
#include <optional>
#include <random>
#include <string>

#include "robot_agent/vision/sim_room_view.hpp"
#include "robot_agent/vision/sim_stereo_rig.hpp"
#include "robot_agent/vision/stereo_calibration.hpp"
#include "shared/world/world_map.hpp"

namespace leadtime::vision_test {

using namespace std::chrono_literals;

inline constexpr double gravity_mps2 = 9.81;
inline const Eigen::Vector3d launcher_mouth_m{4.65, 0.0, 1.15};
// The arm's table top (shared/data/maps/catching.map): a ball lower than this near the
// arm has landed on it.
inline constexpr double table_top_m = 0.75;

struct BallisticThrow {
  Eigen::Vector3d launch_m = launcher_mouth_m;
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();
  std::chrono::nanoseconds launch_time{0};
  double radius_m = 0.035;

  // Launched at `launch_time` so as to reach `target_m` `flight_s` later.
  static BallisticThrow into(const Eigen::Vector3d& target_m, double flight_s, std::chrono::nanoseconds launch_time,
                             const Eigen::Vector3d& from_m = launcher_mouth_m) {
    BallisticThrow t;
    t.launch_m = from_m;
    t.launch_time = launch_time;
    t.velocity_mps = (target_m - from_m) / flight_s;
    t.velocity_mps.z() += 0.5 * gravity_mps2 * flight_s;
    return t;
  }

  [[nodiscard]] double flying_s(std::chrono::nanoseconds t) const {
    return std::chrono::duration<double>(t - launch_time).count();
  }

  // Resting in the launcher before the launch; gone once it reaches the floor.
  [[nodiscard]] std::optional<Eigen::Vector3d> at(std::chrono::nanoseconds t) const {
    const double s = flying_s(t);
    if (s <= 0.0) return launch_m;
    Eigen::Vector3d p = launch_m + velocity_mps * s;
    p.z() -= 0.5 * gravity_mps2 * s * s;
    if (p.z() < radius_m) return std::nullopt;
    return p;
  }

  [[nodiscard]] vision::BallPath path() const {
    return [copy = *this](std::chrono::nanoseconds t) { return copy.at(t); };
  }
};

// A throw into the catching window (x = 0.4 m, 60 × 60 cm around y = 0,
// z = 1.2 m), 0.6–1.0 s in the air (thesis ch. 1: an indoor throw flies
// for at most 600–1000 ms).
inline BallisticThrow random_throw(std::mt19937_64& rng, std::chrono::nanoseconds launch_time) {
  std::uniform_real_distribution<double> across(-0.3, 0.3), flight(0.6, 1.0);
  const Eigen::Vector3d target(0.4, across(rng), 1.2 + across(rng));
  return BallisticThrow::into(target, flight(rng), launch_time);
}

inline std::string sim_calibration_file() {
  return std::string(LEADTIME_CALIBRATIONS_DIR) + "/sim_stereo.yml";
}

inline vision::StereoCalibration sim_calibration() {
  return vision::load_stereo_calibration(sim_calibration_file());
}

inline vision::SimScene catching_scene(bool distractors = true) {
  vision::SimScene scene;
  scene.map = world::load_world_map(std::string(LEADTIME_MAPS_DIR) + "/catching.map");
  if (distractors) scene.boxes = vision::catching_room_distractors();
  return scene;
}

}  // namespace leadtime::vision_test
