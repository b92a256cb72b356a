#pragma once

// The catching arm's safe workspace (thesis §4.2.2, Fig. 4.9): where the base
// of the catching can may be commanded so the arm's controller always finds
// a collision-free inverse kinematics solution. Four walls around joint 2:
//   outer sphere   |p − j2| ≤ 63 cm  (reach)
//   inner sphere   |p − j2| ≥ 37 cm  (with the two planes: a quarter-sphere)
//   floor plane    n_f·(p − j2) ≥ d_f, horizontal through joint 2 (the table)
//   back plane     n_b·(p − j2) ≥ d_b, vertical through joint 2 (the wall behind)
// Plane normals point into the safe side. Everything is in the arm's command
// frame (default: x forward, away from the robot's back wall; z up).
//
// The force law is a stiff spring on the penetration depth plus a damper on
// motion INTO the wall only, so the handle does not stick on its way out:
//   F = Σ_walls  k·depth·n − b·min(0, v·n)·n      (n: the wall's inward normal)
// Hot-path members are noexcept and allocation-free.

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>

namespace leadtime::haptics {

struct VirtualWallsParams {
  Eigen::Vector3d joint2_m = Eigen::Vector3d::Zero();
  double outer_radius_m = 0.63;
  double inner_radius_m = 0.37;
  Eigen::Vector3d floor_normal = Eigen::Vector3d::UnitZ();  // into the safe side; normalized on construction
  double floor_offset_m = 0.0;                              // of the plane from joint 2, along the normal
  Eigen::Vector3d back_normal = Eigen::Vector3d::UnitX();
  double back_offset_m = 0.0;
  double stiffness_n_per_m = 2000.0;
  double damping_n_s_per_m = 20.0;
};

enum class Wall : std::uint8_t { outer_sphere = 0, inner_sphere, floor_plane, back_plane };
inline constexpr std::size_t wall_count = 4;

struct WallContact {
  double depth_m = 0.0;                               // penetration; 0 on the safe side
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  // unit, into the safe side
};

class VirtualWalls {
 public:
  // Throws leadtime::Error naming the field for non-finite values, a zero
  // plane normal, radii not 0 ≤ inner < outer, negative gains, or walls that
  // leave no safe point at all.
  explicit VirtualWalls(VirtualWallsParams params);

  // Within every wall, allowing `tolerance_m` of penetration.
  [[nodiscard]] bool inside(const Eigen::Vector3d& p, double tolerance_m = 0.0) const noexcept;

  // How deep `p` is in one wall, and that wall's inward normal there.
  [[nodiscard]] WallContact contact(Wall wall, const Eigen::Vector3d& p) const noexcept;

  // The walls' force on a point at `p` moving with `v` [N]; zero inside.
  [[nodiscard]] Eigen::Vector3d force_n(const Eigen::Vector3d& p, const Eigen::Vector3d& v) const noexcept;

  // The nearest safe point (p itself when inside, or within 1e-12 m of it,
  // so projecting twice changes nothing), for bounding commands.
  [[nodiscard]] Eigen::Vector3d project_inside(const Eigen::Vector3d& p) const noexcept;

  [[nodiscard]] const VirtualWallsParams& params() const noexcept { return params_; }

 private:
  // The nearest safe point to `q` (relative to joint 2); false if none exists.
  [[nodiscard]] bool nearest_relative(const Eigen::Vector3d& q, Eigen::Vector3d& out) const noexcept;
  [[nodiscard]] bool inside_relative(const Eigen::Vector3d& q, double tolerance_m) const noexcept;

  VirtualWallsParams params_;
};

}  // namespace leadtime::haptics
