#include "server/haptics/virtual_walls.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "shared/core/error.hpp"

namespace leadtime::haptics {
namespace {

using Eigen::Vector3d;

// Default walls: joint 2 at the origin, safe where 0.37 ≤ |p| ≤ 0.63, z ≥ 0, x ≥ 0;
// 2000 N/m, 20 N·s/m.
const VirtualWalls walls{VirtualWallsParams{}};

void expect_vec(const Vector3d& actual, const Vector3d& expected, double tolerance = 1e-9) {
  EXPECT_NEAR((actual - expected).norm(), 0.0, tolerance) << "got " << actual.transpose() << ", expected "
                                                            << expected.transpose();
}

TEST(VirtualWalls, NoForceInsideTheSafeWorkspace) {
  for (const Vector3d& p : {Vector3d(0.5, 0.0, 0.1), Vector3d(0.01, 0.4, 0.3), Vector3d(0.3, -0.3, 0.3)}) {
    EXPECT_TRUE(walls.inside(p));
    EXPECT_EQ(walls.force_n(p, Vector3d(1.0, -2.0, 3.0)), Vector3d::Zero());
    EXPECT_EQ(walls.project_inside(p), p) << "a safe point is its own nearest";
  }
}

TEST(VirtualWalls, TheOuterSpherePushesInwardByItsPenetration) {
  const Vector3d dir(0.8, 0.0, 0.6);
  const Vector3d p = 0.66 * dir;  // 3 cm beyond 63 cm
  EXPECT_FALSE(walls.inside(p));
  const WallContact c = walls.contact(Wall::outer_sphere, p);
  EXPECT_NEAR(c.depth_m, 0.03, 1e-12);
  expect_vec(c.normal, -dir);
  expect_vec(walls.force_n(p, Vector3d::Zero()), Vector3d(-48.0, 0.0, -36.0));
}

TEST(VirtualWalls, TheInnerSpherePushesOutward) {
  const Vector3d dir(0.6, 0.0, 0.8);
  const Vector3d p = 0.30 * dir;  // 7 cm inside the 37 cm sphere
  EXPECT_NEAR(walls.contact(Wall::inner_sphere, p).depth_m, 0.07, 1e-12);
  expect_vec(walls.force_n(p, Vector3d::Zero()), Vector3d(84.0, 0.0, 112.0));
}

TEST(VirtualWalls, TheFloorPushesUpAndTheBackPlaneForward) {
  expect_vec(walls.force_n(Vector3d(0.5, 0.1, -0.01), Vector3d::Zero()), Vector3d(0.0, 0.0, 20.0));
  expect_vec(walls.force_n(Vector3d(-0.02, 0.5, 0.1), Vector3d::Zero()), Vector3d(40.0, 0.0, 0.0));
  // In the corner both push, each by its own depth.
  expect_vec(walls.force_n(Vector3d(-0.01, 0.5, -0.02), Vector3d::Zero()), Vector3d(20.0, 0.0, 40.0));
}

TEST(VirtualWalls, ForceIsProportionalToPenetration) {
  for (const double depth_m : {0.001, 0.002, 0.004, 0.016}) {
    EXPECT_NEAR(walls.force_n(Vector3d(0.5, 0.0, -depth_m), Vector3d::Zero()).z(), 2000.0 * depth_m, 1e-9);
    // On both planes (x = 0, z = 0 are still safe), beyond the outer sphere only.
    EXPECT_NEAR(walls.force_n(Vector3d(0.0, 0.63 + depth_m, 0.0), Vector3d::Zero()).y(), -2000.0 * depth_m, 1e-9);
  }
}

TEST(VirtualWalls, DampingActsOnlyOnMotionIntoTheWall) {
  const Vector3d p(0.5, 0.1, -0.01);  // 1 cm under the floor: 20 N of spring
  EXPECT_NEAR(walls.force_n(p, Vector3d(0.0, 0.0, -0.1)).z(), 20.0 + 20.0 * 0.1, 1e-9) << "going deeper";
  EXPECT_NEAR(walls.force_n(p, Vector3d(0.0, 0.0, 0.1)).z(), 20.0, 1e-9) << "leaving: no pull back, no sticking";
  expect_vec(walls.force_n(p, Vector3d(0.3, -0.2, 0.0)), Vector3d(0.0, 0.0, 20.0));  // sliding along it
  // The outer sphere: moving outward radially is into that wall.
  const Vector3d q(0.0, 0.64, 0.0);
  EXPECT_NEAR(walls.force_n(q, Vector3d(0.0, 0.5, 0.0)).y(), -(20.0 + 10.0), 1e-9);
  EXPECT_NEAR(walls.force_n(q, Vector3d(0.0, -0.5, 0.0)).y(), -20.0, 1e-9);
}

TEST(VirtualWalls, ProjectionsOfKnownPoints) {
  const Vector3d far(1.0, 0.0, 0.5);
  expect_vec(walls.project_inside(far), far * (0.63 / far.norm()), 1e-12);
  const Vector3d near_joint(0.2, 0.0, 0.1);
  expect_vec(walls.project_inside(near_joint), near_joint * (0.37 / near_joint.norm()), 1e-12);
  expect_vec(walls.project_inside(Vector3d(0.5, 0.0, -0.3)), Vector3d(0.5, 0.0, 0.0), 1e-12);
  // Behind and below joint 2: the nearest safe points are the corners where
  // the two planes meet the small sphere.
  const Vector3d behind(-0.2, 0.0, -0.2);
  const Vector3d projected = walls.project_inside(behind);
  EXPECT_NEAR((projected - behind).norm(), std::sqrt(0.37 * 0.37 + 0.08), 1e-12);
  EXPECT_NEAR(std::abs(projected.y()), 0.37, 1e-12);
}

// The nearest point of the safe set from outside lies on its boundary: the
// quarter-spheres and the two plane pieces. Sampled on a fine grid, the
// nearest sample is a slow, independent reference.
class BoundarySamples {
 public:
  explicit BoundarySamples(int n) {
    const double half_pi = std::numbers::pi / 2;
    for (int i = 0; i <= n; ++i) {
      for (int j = 0; j <= 2 * n; ++j) {
        const double polar = half_pi * i / n;             // from +z down to the floor
        const double azimuth = -half_pi + half_pi * j / n;  // x ≥ 0 half
        const Vector3d dir(std::sin(polar) * std::cos(azimuth), std::sin(polar) * std::sin(azimuth), std::cos(polar));
        points_.push_back(0.63 * dir);
        points_.push_back(0.37 * dir);
        const double radius = 0.37 + 0.26 * i / n;
        const double angle = std::numbers::pi * j / (2 * n);
        points_.emplace_back(radius * std::sin(angle), -radius * std::cos(angle), 0.0);  // floor, x ≥ 0
        points_.emplace_back(0.0, -radius * std::cos(angle), radius * std::sin(angle));  // back plane, z ≥ 0
      }
    }
  }
  [[nodiscard]] double distance(const Vector3d& p) const {
    double best = 1e9;
    for (const auto& s : points_) best = std::min(best, (s - p).squaredNorm());
    return std::sqrt(best);
  }

 private:
  std::vector<Vector3d> points_;
};

TEST(VirtualWalls, OutsidePointsProjectOntoTheBoundaryAndNoFartherThanAnySafePoint) {
  const BoundarySamples reference(120);
  const double grid_error_m = 0.63 * std::numbers::pi / 2 / 120;  // sample spacing bounds the reference's excess
  std::mt19937_64 rng(4242);
  std::uniform_real_distribution<double> coord(-0.9, 0.9);
  int tested = 0;
  while (tested < 200) {
    const Vector3d p(coord(rng), coord(rng), coord(rng));
    if (walls.inside(p)) continue;
    ++tested;
    const Vector3d s = walls.project_inside(p);
    EXPECT_TRUE(walls.inside(s, 1e-9)) << p.transpose();
    // On the boundary: some wall is touched within 1e-9.
    const double r = s.norm();
    const double gap = std::min({std::abs(r - 0.63), std::abs(r - 0.37), std::abs(s.z()), std::abs(s.x())});
    EXPECT_LT(gap, 1e-9) << p.transpose();
    const double d = (s - p).norm();
    const double ref = reference.distance(p);
    EXPECT_LE(d, ref + 1e-9) << "a sampled safe point is nearer to " << p.transpose();
    EXPECT_GE(d, ref - grid_error_m) << p.transpose();
    EXPECT_EQ(walls.project_inside(s), s) << "projecting again changes nothing";
  }
}

TEST(VirtualWalls, EverythingIsConfigurable) {
  VirtualWallsParams p;
  p.joint2_m = Vector3d(0.1, 0.2, 0.3);
  p.outer_radius_m = 0.5;
  p.inner_radius_m = 0.2;
  p.floor_normal = Vector3d(0.0, 0.0, 2.0);  // normalized on construction
  p.floor_offset_m = 0.05;                    // a table 5 cm above joint 2
  p.back_normal = Vector3d(0.0, 1.0, 0.0);    // the robot's back wall faces +y
  p.stiffness_n_per_m = 1000.0;
  p.damping_n_s_per_m = 5.0;
  const VirtualWalls w(p);
  const Vector3d j2 = p.joint2_m;
  EXPECT_TRUE(w.inside(j2 + Vector3d(0.0, 0.3, 0.1)));
  EXPECT_FALSE(w.inside(j2 + Vector3d(0.0, 0.3, 0.04))) << "under the raised table";
  expect_vec(w.force_n(j2 + Vector3d(0.0, 0.3, 0.04), Vector3d(0, 0, -0.2)), Vector3d(0.0, 0.0, 10.0 + 1.0));
  expect_vec(w.force_n(j2 + Vector3d(0.0, -0.03, 0.3), Vector3d::Zero()), Vector3d(0.0, 30.0, 0.0));
  expect_vec(w.project_inside(j2 + Vector3d(0.0, 0.3, 0.0)), j2 + Vector3d(0.0, 0.3, 0.05), 1e-12);
  EXPECT_NEAR(w.params().floor_normal.norm(), 1.0, 1e-15);
}

TEST(VirtualWalls, RefusesWallsThatMakeNoSense) {
  VirtualWallsParams p;
  p.inner_radius_m = 0.7;
  EXPECT_THROW(VirtualWalls{p}, Error) << "inner beyond outer";
  p = {};
  p.back_normal = Vector3d::Zero();
  EXPECT_THROW(VirtualWalls{p}, Error);
  p = {};
  p.stiffness_n_per_m = -1.0;
  EXPECT_THROW(VirtualWalls{p}, Error);
  p = {};
  p.floor_offset_m = 0.7;  // the table above the reach
  try {
    VirtualWalls w(p);
    ADD_FAILURE() << "accepted an empty workspace";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no safe workspace"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace leadtime::haptics
