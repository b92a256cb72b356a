#include "server/haptics/virtual_walls.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "shared/core/error.hpp"

namespace leadtime::haptics {
namespace {

// Candidates computed on a wall carry rounding error; they count as safe this close.
constexpr double on_wall_tolerance_m = 1e-12;
constexpr double degenerate = 1e-12;

// A unit vector perpendicular to `n` (unit).
Eigen::Vector3d perpendicular(const Eigen::Vector3d& n) noexcept {
  const Eigen::Vector3d other = std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  return n.cross(other).normalized();
}

// The nearest point of a closed set lies on the walls that are active there,
// and is a local minimum of the distance on their intersection: a face
// (sphere, plane), an edge (circle, line) or a vertex. So the nearest
// safe point is the nearest safe one among the few such points.
class Candidates {
 public:
  Candidates(const Eigen::Vector3d& q, const VirtualWalls& walls, double tolerance_m) noexcept
      : q_(q), walls_(walls), tolerance_m_(tolerance_m) {}

  void consider(const Eigen::Vector3d& c) noexcept {
    if (!c.allFinite()) return;
    const double d2 = (c - q_).squaredNorm();
    if (d2 >= best_d2_) return;
    if (!walls_.inside(c + walls_.params().joint2_m, tolerance_m_)) return;
    best_d2_ = d2;
    best_ = c;
  }

  [[nodiscard]] bool found() const noexcept { return best_d2_ < std::numeric_limits<double>::infinity(); }
  [[nodiscard]] const Eigen::Vector3d& best() const noexcept { return best_; }

 private:
  Eigen::Vector3d q_;
  const VirtualWalls& walls_;
  double tolerance_m_;
  double best_d2_ = std::numeric_limits<double>::infinity();
  Eigen::Vector3d best_ = Eigen::Vector3d::Zero();
};

}  // namespace

VirtualWalls::VirtualWalls(VirtualWallsParams params) : params_(std::move(params)) {
  auto& p = params_;
  if (!p.joint2_m.allFinite()) throw Error("virtual walls: joint2_m must be finite");
  if (!std::isfinite(p.outer_radius_m) || !std::isfinite(p.inner_radius_m) || p.inner_radius_m < 0.0 ||
      !(p.inner_radius_m < p.outer_radius_m)) {
    throw Error("virtual walls: radii must satisfy 0 <= inner_radius_m < outer_radius_m");
  }
  for (auto [normal, name] : {std::pair{&p.floor_normal, "floor_normal"}, std::pair{&p.back_normal, "back_normal"}}) {
    if (!normal->allFinite() || normal->norm() < 1e-9) throw Error(std::string("virtual walls: ") + name + " must be a non-zero vector");
    normal->normalize();
  }
  if (!std::isfinite(p.floor_offset_m) || !std::isfinite(p.back_offset_m)) {
    throw Error("virtual walls: plane offsets must be finite");
  }
  if (!std::isfinite(p.stiffness_n_per_m) || p.stiffness_n_per_m < 0.0 || !std::isfinite(p.damping_n_s_per_m) ||
      p.damping_n_s_per_m < 0.0) {
    throw Error("virtual walls: stiffness_n_per_m and damping_n_s_per_m must be finite and not negative");
  }
  Eigen::Vector3d any;
  if (!nearest_relative(Eigen::Vector3d::Zero(), any)) {
    throw Error("virtual walls: the spheres and planes leave no safe workspace");
  }
}

bool VirtualWalls::inside_relative(const Eigen::Vector3d& q, double tolerance_m) const noexcept {
  const double r = q.norm();
  return r <= params_.outer_radius_m + tolerance_m && r >= params_.inner_radius_m - tolerance_m &&
         params_.floor_normal.dot(q) >= params_.floor_offset_m - tolerance_m &&
         params_.back_normal.dot(q) >= params_.back_offset_m - tolerance_m;
}

bool VirtualWalls::inside(const Eigen::Vector3d& p, double tolerance_m) const noexcept {
  return inside_relative(p - params_.joint2_m, tolerance_m);
}

WallContact VirtualWalls::contact(Wall wall, const Eigen::Vector3d& p) const noexcept {
  const Eigen::Vector3d q = p - params_.joint2_m;
  const double r = q.norm();
  WallContact c;
  switch (wall) {
    case Wall::outer_sphere:
      c.normal = r > 0.0 ? Eigen::Vector3d(-q / r) : Eigen::Vector3d(-params_.floor_normal);
      c.depth_m = std::max(0.0, r - params_.outer_radius_m);
      break;
    case Wall::inner_sphere: {
      // At joint 2 itself any way out will do: take the one between the planes' normals.
      Eigen::Vector3d out = params_.floor_normal + params_.back_normal;
      if (out.norm() < degenerate) out = params_.floor_normal;
      c.normal = r > degenerate ? Eigen::Vector3d(q / r) : Eigen::Vector3d(out.normalized());
      c.depth_m = std::max(0.0, params_.inner_radius_m - r);
      break;
    }
    case Wall::floor_plane:
      c.normal = params_.floor_normal;
      c.depth_m = std::max(0.0, params_.floor_offset_m - params_.floor_normal.dot(q));
      break;
    case Wall::back_plane:
      c.normal = params_.back_normal;
      c.depth_m = std::max(0.0, params_.back_offset_m - params_.back_normal.dot(q));
      break;
  }
  return c;
}

Eigen::Vector3d VirtualWalls::force_n(const Eigen::Vector3d& p, const Eigen::Vector3d& v) const noexcept {
  Eigen::Vector3d f = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < wall_count; ++i) {
    const WallContact c = contact(static_cast<Wall>(i), p);
    if (c.depth_m <= 0.0) continue;
    const double into_mps = std::min(0.0, v.dot(c.normal));  // negative while going deeper
    f += (params_.stiffness_n_per_m * c.depth_m - params_.damping_n_s_per_m * into_mps) * c.normal;
  }
  return f;
}

Eigen::Vector3d VirtualWalls::project_inside(const Eigen::Vector3d& p) const noexcept {
  const Eigen::Vector3d q = p - params_.joint2_m;
  // Within rounding of a wall counts as inside, so projecting twice changes nothing.
  if (inside_relative(q, on_wall_tolerance_m)) return p;
  Eigen::Vector3d nearest;
  if (!nearest_relative(q, nearest)) return p;  // cannot happen: construction checked a safe point exists
  return nearest + params_.joint2_m;
}

bool VirtualWalls::nearest_relative(const Eigen::Vector3d& q, Eigen::Vector3d& out) const noexcept {
  Candidates c(q, *this, on_wall_tolerance_m);
  const double radii[2] = {params_.outer_radius_m, params_.inner_radius_m};
  const Eigen::Vector3d normals[2] = {params_.floor_normal, params_.back_normal};
  const double offsets[2] = {params_.floor_offset_m, params_.back_offset_m};
  const double r = q.norm();

  // Faces: the spheres, radially; the planes, orthogonally.
  for (const double radius : radii) {
    if (r > degenerate) {
      c.consider(q * (radius / r));
    } else {
      for (const Eigen::Vector3d& n : normals) c.consider(radius * n);
      c.consider(radius * (normals[0] + normals[1]).normalized());
    }
  }
  for (int i = 0; i < 2; ++i) c.consider(q - (normals[i].dot(q) - offsets[i]) * normals[i]);

  // Edges: each sphere with each plane (a circle), and the two planes (a line).
  for (const double radius : radii) {
    for (int i = 0; i < 2; ++i) {
      const double s2 = radius * radius - offsets[i] * offsets[i];
      if (s2 < 0.0) continue;
      const double s = std::sqrt(s2);
      const Eigen::Vector3d centre = offsets[i] * normals[i];
      const Eigen::Vector3d in_plane = q - (normals[i].dot(q) - offsets[i]) * normals[i] - centre;
      if (in_plane.norm() > degenerate) {
        c.consider(centre + s * in_plane.normalized());
      } else {
        const Eigen::Vector3d u = perpendicular(normals[i]);
        const Eigen::Vector3d w = normals[i].cross(u);
        for (const Eigen::Vector3d& dir : {u, Eigen::Vector3d(-u), w, Eigen::Vector3d(-w)}) c.consider(centre + s * dir);
      }
    }
  }
  const Eigen::Vector3d axis = normals[0].cross(normals[1]);
  if (axis.norm() > degenerate) {
    const Eigen::Vector3d e = axis.normalized();
    const double cos01 = normals[0].dot(normals[1]);
    const Eigen::Vector3d x0 = ((offsets[0] - offsets[1] * cos01) * normals[0] + (offsets[1] - offsets[0] * cos01) * normals[1]) /
                               (1.0 - cos01 * cos01);
    c.consider(x0 + (q - x0).dot(e) * e);
    // Vertices: where that line meets each sphere.
    for (const double radius : radii) {
      const double b = x0.dot(e);
      const double disc = b * b - (x0.squaredNorm() - radius * radius);
      if (disc < 0.0) continue;
      c.consider(x0 + (-b + std::sqrt(disc)) * e);
      c.consider(x0 + (-b - std::sqrt(disc)) * e);
    }
  }
  if (!c.found()) return false;
  out = c.best();
  return true;
}

}  // namespace leadtime::haptics
