#include "server/haptics/obstacle_field.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <string>

#include "shared/core/error.hpp"
#include "shared/world/arc_contact.hpp"
#include "tests/support/random_world.hpp"

namespace leadtime::haptics {
namespace {

using world::CollisionWorld;
using world::Pose2;

constexpr double pi = std::numbers::pi;

// A hall 20 m long (x 0..20) and 20 m wide (y −10..10).
CollisionWorld hall(const std::string& things = "", double radius_m = 0.25) {
  return CollisionWorld(
      world::parse_world_map("leadtime-map 1\nroom hall 0 -10 20 -10 20 10 0 10\n" + things, "hall.map"), radius_m);
}

ObstacleFieldParams defaults() {
  return ObstacleFieldParams{};
}

TEST(ObstacleField, OpenFloorGivesNoForceAndTestsEverySampleWithinTheLimits) {
  const CollisionWorld w = hall();
  const ObstacleField field(w, defaults());
  const ObstacleForce f = field.compute({10.0, 0.0, 0.0}, {1.0, 0.0});
  EXPECT_EQ(f.fx_n, 0.0);
  EXPECT_EQ(f.fy_n, 0.0);
  EXPECT_EQ(f.collision_points, 0u);
  // Speeds 1.0 ± 0.75 m/s in 40 steps: the 33 up to 1.5 m/s are within the limit; all 40 curvatures (±2.5 /m) are.
  EXPECT_EQ(f.samples_tested, 40u * 33u);
}

// The force eq. 3.8 gives for the collision points the field reports.
std::pair<double, double> expected_force(const ObstacleFieldParams& p, const ObstacleSamples& s,
                                         const drive::Command& handle) {
  double fx = 0.0, fy = 0.0;
  const double hx = -p.mapping.curvature_scale_m_per_inv_m * handle.curvature_per_m;
  const double hy = p.mapping.speed_scale_m_per_mps * handle.speed_mps;
  for (std::size_t i = 0; i < s.collision_count; ++i) {
    const double dx = -p.mapping.curvature_scale_m_per_inv_m * s.collisions[i].curvature_per_m - hx;
    const double dy = p.mapping.speed_scale_m_per_mps * s.collisions[i].speed_mps - hy;
    const double r = std::max(std::hypot(dx, dy), p.min_distance_m);
    fx -= p.k_obstacle_n_m2 * dx / (r * r * r);
    fy -= p.k_obstacle_n_m2 * dy / (r * r * r);
  }
  return {fx, fy};
}

TEST(ObstacleField, AWallAheadPushesTheHandleTowardsLowerSpeed) {
  const CollisionWorld w = hall();
  ObstacleFieldParams p = defaults();
  p.curvature_samples = 41;  // a column at exactly κ = 0
  const ObstacleField field(w, p);
  // 0.85 m of free floor ahead (wall at x = 20, robot radius 0.25): braking collides above √(2 · 0.85) m/s.
  const drive::Command handle{0.6, 0.0};
  ObstacleSamples s;
  const ObstacleForce f = field.compute({18.9, 0.0, 0.0}, handle, &s);
  EXPECT_LT(f.fy_n, -0.01);
  EXPECT_NEAR(f.fx_n, 0.0, 1e-9 * std::abs(f.fy_n));  // a symmetric scene
  const auto [fx, fy] = expected_force(p, s, handle);
  EXPECT_NEAR(f.fx_n, fx, 1e-12);
  EXPECT_NEAR(f.fy_n, fy, 1e-12);
  EXPECT_EQ(f.collision_points, s.collision_count);
  // The straight column's obstacle point is its first speed whose braking distance exceeds 0.85 m.
  const std::size_t straight = 20;
  ASSERT_EQ(s.curvature_per_m[straight], 0.0);
  std::size_t first = 0;
  while (s.speed_mps[first] * s.speed_mps[first] / 2.0 <= 0.85) ++first;
  EXPECT_EQ(s.verdict(first, straight), SampleVerdict::collides);
  EXPECT_EQ(s.verdict(first - 1, straight), SampleVerdict::free);
  EXPECT_EQ(s.verdict(first + 1, straight), SampleVerdict::untested);  // the walk stopped there
  EXPECT_NEAR(s.speed_mps[first], std::sqrt(1.7), 1.5 / 39.0);
  // Nothing collides backwards: the downward walks end at the lowest allowed speed.
  for (std::size_t i = 0; i < s.collision_count; ++i) EXPECT_GT(s.collisions[i].speed_mps, 1.2);
}

TEST(ObstacleField, ThePushGrowsAsTheWallComesCloserAndAsTheHandleSpeedsUp) {
  const CollisionWorld w = hall();
  const ObstacleField field(w, defaults());
  double previous = 0.0;
  for (const double x : {19.1, 19.2, 19.3, 19.4}) {
    const ObstacleForce f = field.compute({x, 0.0, 0.0}, {0.4, 0.0});
    EXPECT_LT(f.fy_n, previous) << "robot at x = " << x;
    previous = f.fy_n;
  }
  EXPECT_LT(previous, -1.0);  // 0.35 m from the wall at 0.4 m/s: a firm push
  previous = 0.0;
  for (const double v : {0.6, 0.8, 1.0, 1.2}) {
    const ObstacleForce f = field.compute({18.9, 0.0, 0.0}, {v, 0.0});
    EXPECT_LT(f.fy_n, previous) << "handle at " << v << " m/s";
    previous = f.fy_n;
  }
}

TEST(ObstacleField, AHandleInsideAnObstacleRegionIsPushedOutNeverDeeper) {
  // 0.85 m of free floor ahead: straight on, braking collides above √1.7 ≈ 1.30 m/s.
  const CollisionWorld w = hall();
  const ObstacleField field(w, defaults());
  const double just_outside = field.compute({18.9, 0.0, 0.0}, {1.25, 0.0}).fy_n;
  EXPECT_LT(just_outside, -1.0);
  for (const double v : {1.35, 1.40, 1.45, 1.50}) {
    ObstacleSamples s;
    const ObstacleForce f = field.compute({18.9, 0.0, 0.0}, {v, 0.0}, &s);
    EXPECT_LT(f.fy_n, -1.0) << "handle at " << v << " m/s: pushed toward standstill";
    // No obstacle point between standstill and the handle on the straight column.
    for (std::size_t i = 0; i < s.collision_count; ++i) {
      if (s.collisions[i].curvature_per_m == 0.0) {
        EXPECT_GT(s.collisions[i].speed_mps, v);
      }
    }
  }
  // Backing into a wall behind from inside its region pushes toward standstill too.
  const ObstacleForce back = field.compute({1.1, 0.0, 0.0}, {-1.45, 0.0});
  EXPECT_GT(back.fy_n, 1.0);
}

TEST(ObstacleField, AWallOnTheLeftPushesTheCurvatureToTheRight) {
  const CollisionWorld w = hall();
  const ObstacleFieldParams p = defaults();
  const ObstacleField field(w, p);
  // 1 m from the wall at y = 10, heading along it: left turns (κ > 0) run into it, right turns do not.
  ObstacleSamples s;
  const ObstacleForce f = field.compute({10.0, 9.0, 0.0}, {1.0, 0.0}, &s);
  ASSERT_GT(f.collision_points, 0u);
  for (std::size_t i = 0; i < s.collision_count; ++i) EXPECT_GT(s.collisions[i].curvature_per_m, 0.0);
  EXPECT_GT(f.fx_n, 0.01);
  // Eq. 3.1: x = −kκ κ, so the handle pushed to +x commands a right turn.
  const drive::Command pushed = p.mapping.to_command({0.01, 0.05}, drive::Params{});
  EXPECT_LT(pushed.curvature_per_m, 0.0);
  // The mirror image: a wall on the right pushes the other way, as hard.
  const ObstacleForce mirrored = field.compute({10.0, -9.0, 0.0}, {1.0, 0.0});
  EXPECT_NEAR(mirrored.fx_n, -f.fx_n, 1e-9 * std::abs(f.fx_n));
  EXPECT_NEAR(mirrored.fy_n, f.fy_n, 1e-9 * std::abs(f.fx_n));
}

TEST(ObstacleField, BackingTowardsAWallPushesTowardsHigherSpeed) {
  const CollisionWorld w = hall();
  const ObstacleField field(w, defaults());
  // Facing away from the wall at x = 20, 0.6 m of floor behind: fast reversing collides.
  const ObstacleForce f = field.compute({19.15, 0.0, pi}, {-0.6, 0.0});
  EXPECT_GT(f.fy_n, 0.01);
  EXPECT_GT(f.collision_points, 0u);
}

// Issue 4: braking samples whose stop points are all clear of a 2 cm wall,
// though their arcs cross it.
TEST(ObstacleField, AThinWallYieldsCollisionPointsWhereStopPointsSeeNothing) {
  for (const double radius : {0.0, 0.05}) {
    const CollisionWorld w = hall("rect thin 10.6 0 0.02 4 0\n", radius);  // x 10.59..10.61
    ObstacleFieldParams p = defaults();
    p.curvature_samples = 41;
    p.speed_samples = 10;  // 0.17 m/s apart: the braking distances of two neighbours straddle the wall
    const ObstacleField field(w, p);
    const Pose2 robot{10.0, 0.0, 0.0};
    const drive::Command handle{0.937, 0.0};  // samples at 1.020 (stops short) and 1.187 m/s (stops beyond)
    ObstacleSamples s;
    const ObstacleForce f = field.compute(robot, handle, &s);
    EXPECT_LT(f.fy_n, 0.0) << "R " << radius;
    // Straight ahead no sample stops inside the grown wall, yet the walk finds a collision.
    int stops_inside = 0;
    for (std::size_t i = 0; i < s.speed_samples; ++i) {
      const double v = s.speed_mps[i];
      const auto stop = testing::point_along(robot, 0.0, v >= 0 ? 1.0 : -1.0, v * v / 2.0);
      stops_inside += world::disc_collides(w, stop.x_m, stop.y_m);
    }
    EXPECT_EQ(stops_inside, 0) << "R " << radius;
    bool found = false;
    for (std::size_t i = 0; i < s.collision_count; ++i) {
      if (s.collisions[i].curvature_per_m == 0.0) {
        found = true;
        const double v = s.collisions[i].speed_mps;
        EXPECT_GT(v * v / 2.0, 0.59 - radius);  // brakes to a stop beyond the wall's near face
        EXPECT_GT(v * v / 2.0, 0.61 + radius);  // ... and beyond its far face: the stop point is free
      }
    }
    EXPECT_TRUE(found) << "R " << radius;
  }
}

TEST(ObstacleField, SamplesOutsideTheRobotsLimitsAreSkipped) {
  const CollisionWorld w = hall();
  const ObstacleField field(w, defaults());
  ObstacleSamples s;
  const ObstacleForce f = field.compute({10.0, 0.0, 0.0}, {-1.2, 4.0}, &s);
  // Speeds −1.2 ± 0.75: 28 of 40 are within ±1.5 m/s; curvatures 4 ± 2.5: 28 of 40 within ±5 /m.
  EXPECT_EQ(f.samples_tested, 28u * 28u);
  EXPECT_EQ(s.verdict(0, 0), SampleVerdict::outside_limits);    // −1.95 m/s
  EXPECT_EQ(s.verdict(20, 39), SampleVerdict::outside_limits);  // κ 6.5 /m
  EXPECT_EQ(s.verdict(20, 0), SampleVerdict::free);
}

TEST(ObstacleField, RefusesParametersOutOfRange) {
  const CollisionWorld w = hall();
  ObstacleFieldParams p = defaults();
  p.speed_samples = 1;
  try {
    const ObstacleField field(w, p);
    FAIL() << "accepted a single speed sample";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "obstacle field: speed_samples 1 must be within 2..64");
  }
  p = defaults();
  p.brake_decel_mps2 = 0.0;
  EXPECT_THROW(ObstacleField(w, p), Error);
  p = defaults();
  p.curvature_samples = 65;
  EXPECT_THROW(ObstacleField(w, p), Error);
  p = defaults();
  p.min_distance_m = -1.0;
  EXPECT_THROW(ObstacleField(w, p), Error);
}

// ---- The fast field against a brute-force reference on random scenes ----

enum class Reference { free, collides, too_close_to_call };

// Marches the sample's own braking arc with the disc test.
Reference reference_verdict(const CollisionWorld& w, const Pose2& robot, double v, double kappa, double brake) {
  constexpr double margin = 1e-3;  // the march resolves 0.1 mm; closer calls are not compared
  if (v == 0.0) return Reference::free;
  const double s = v * v / (2.0 * brake);
  const double hit = testing::marched_contact(w, robot, kappa, v > 0 ? 1.0 : -1.0, s + margin);
  if (hit < s - margin) return Reference::collides;
  if (hit > s + margin) return Reference::free;
  return Reference::too_close_to_call;
}

TEST(ObstacleField, VerdictsMatchAMarchedReferenceOnSeededRandomScenes) {
  std::mt19937_64 rng(4242);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  ObstacleFieldParams p = defaults();
  int compared = 0, collisions = 0, close_calls = 0, scenes = 0;
  for (int scene = 0; scene < 60; ++scene) {
    const world::WorldMap map = testing::random_world_map(rng);
    const CollisionWorld w(map, 0.25 * u(rng));
    const ObstacleField field(w, p);
    for (int k = 0; k < 3; ++k) {
      Pose2 robot{-2.5 + 5.0 * u(rng), -2.5 + 5.0 * u(rng), pi * (2.0 * u(rng) - 1.0)};
      if (world::disc_collides(w, robot.x_m, robot.y_m)) continue;
      ++scenes;
      const drive::Command handle{3.0 * u(rng) - 1.5, 10.0 * u(rng) - 5.0};
      ObstacleSamples all;
      field.classify(robot, handle, all);
      for (std::size_t j = 0; j < all.curvature_samples; ++j) {
        for (std::size_t i = 0; i < all.speed_samples; ++i) {
          const SampleVerdict fast = all.verdict(i, j);
          if (fast == SampleVerdict::outside_limits) continue;
          const Reference slow =
              reference_verdict(w, robot, all.speed_mps[i], all.curvature_per_m[j], p.brake_decel_mps2);
          if (slow == Reference::too_close_to_call) {
            ++close_calls;
            continue;
          }
          ++compared;
          collisions += slow == Reference::collides;
          ASSERT_EQ(fast == SampleVerdict::collides, slow == Reference::collides)
              << "scene " << scene << " v " << all.speed_mps[i] << " kappa " << all.curvature_per_m[j];
        }
      }
      // The walks of compute() stop exactly where classify() says the first collision is.
      ObstacleSamples walked;
      const ObstacleForce f = field.compute(robot, handle, &walked);
      std::size_t expected_points = 0;
      bool decidable = true;
      for (std::size_t j = 0; j < all.curvature_samples; ++j) {
        const int n = static_cast<int>(all.speed_samples);
        const auto verdict = [&](int i) { return all.verdict(static_cast<std::size_t>(i), j); };
        const auto first_hit = [&](int from, int step) {
          for (int i = from; i >= 0 && i < n; i += step) {
            if (verdict(i) == SampleVerdict::collides) return i;
          }
          return -1;
        };
        if (std::abs(all.curvature_per_m[j]) > p.max_curvature_per_m) continue;
        const int half = n / 2;
        // Is the handle itself inside an obstacle region of this column?
        const Reference at_handle =
            reference_verdict(w, robot, handle.speed_mps, all.curvature_per_m[j], p.brake_decel_mps2);
        if (at_handle == Reference::too_close_to_call) {
          decidable = false;
          continue;
        }
        if (at_handle != Reference::collides) {
          for (const int i : {first_hit(half, 1), first_hit(half - 1, -1)}) {
            if (i < 0) continue;
            ++expected_points;
            EXPECT_EQ(walked.verdict(static_cast<std::size_t>(i), j), SampleVerdict::collides);
          }
          continue;
        }
        // Inside: one point right beyond the handle, away from standstill, and
        // toward standstill the first collision after leaving the handle's region.
        const int away_step = handle.speed_mps > 0.0 ? 1 : -1;
        const int away_start = handle.speed_mps > 0.0 ? half : half - 1;
        ++expected_points;
        if (verdict(away_start) != SampleVerdict::outside_limits) {
          EXPECT_EQ(walked.verdict(static_cast<std::size_t>(away_start), j), SampleVerdict::collides);
        }
        int i = handle.speed_mps > 0.0 ? half - 1 : half;
        while (i >= 0 && i < n && verdict(i) == SampleVerdict::collides && all.speed_mps[i] * handle.speed_mps > 0.0) {
          i -= away_step;
        }
        if (i >= 0 && i < n && first_hit(i, -away_step) >= 0) ++expected_points;
      }
      if (!decidable) continue;
      EXPECT_EQ(f.collision_points, expected_points);
    }
  }
  EXPECT_GT(scenes, 120);
  EXPECT_GT(compared, 100000);
  EXPECT_GT(collisions, compared / 20);  // the scenes are not empty
  EXPECT_LT(close_calls, compared / 100);
  std::printf("[ info ] %d scenes: %d samples compared, %d colliding, %d too close to call\n", scenes, compared,
              collisions, close_calls);
}

}  // namespace
}  // namespace leadtime::haptics
