#pragma once

// Seeded random worlds for the collision cross-checks, and the slow, plain
// reference they are checked against: march along the arc in 0.1 mm steps,
// testing the disc at every step.

#include <cmath>
#include <numbers>
#include <random>
#include <string>

#include "shared/models/diff_drive.hpp"
#include "shared/world/collision_world.hpp"
#include "shared/world/world_map.hpp"

namespace leadtime::testing {

// A star-shaped room (not convex, in general) of radius 3–6 m around the
// origin with 4–15 things in it: circles, rectangles from 2 cm walls to
// tables, and star-shaped polygons. Things may poke through the walls: the
// collision geometry does not mind.
inline world::WorldMap random_world_map(std::mt19937_64& rng) {
  using world::Point2;
  constexpr double pi = std::numbers::pi;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  world::WorldMap map;
  map.room.name = "room";
  const int corners = 6 + static_cast<int>(rng() % 7);
  for (int i = 0; i < corners; ++i) {
    const double a = 2.0 * pi * (i + 0.2 + 0.6 * u(rng)) / corners;
    const double r = 3.0 + 3.0 * u(rng);
    map.room.outline.push_back({r * std::cos(a), r * std::sin(a)});
  }
  const int things = 4 + static_cast<int>(rng() % 12);
  for (int i = 0; i < things; ++i) {
    world::Entity e;
    e.name = "thing-" + std::to_string(i);
    const Point2 c{-2.5 + 5.0 * u(rng), -2.5 + 5.0 * u(rng)};
    const int kind = static_cast<int>(rng() % 3);
    if (kind == 0) {
      e.footprint.kind = world::Footprint::Kind::circle;
      e.footprint.centre = c;
      e.footprint.radius_m = 0.02 + 0.6 * u(rng);
    } else if (kind == 1) {
      e.footprint.kind = world::Footprint::Kind::polygon;
      const world::Pose2 pose{c.x_m, c.y_m, 2.0 * pi * u(rng)};
      const double hl = 0.5 * (0.02 + 2.0 * u(rng)), hw = 0.5 * (0.02 + 1.0 * u(rng));
      e.footprint.vertices = {to_world(pose, {-hl, -hw}), to_world(pose, {hl, -hw}), to_world(pose, {hl, hw}),
                              to_world(pose, {-hl, hw})};
    } else {
      e.footprint.kind = world::Footprint::Kind::polygon;
      const int n = 3 + static_cast<int>(rng() % 6);
      for (int k = 0; k < n; ++k) {
        const double a = 2.0 * pi * (k + 0.1 + 0.8 * u(rng)) / n;
        const double r = 0.05 + 0.7 * u(rng);
        e.footprint.vertices.push_back({c.x_m + r * std::cos(a), c.y_m + r * std::sin(a)});
      }
    }
    map.entities.push_back(std::move(e));
  }
  return map;
}

// Where the robot is after `s` metres along the arc of curvature κ from
// `start`, forwards (direction > 0) or backwards: the drive model's own step.
inline world::Point2 point_along(const world::Pose2& start, double curvature_per_m, double direction, double s) {
  drive::State st{start.x_m, start.y_m, start.heading_rad, 0.0, 0.0};
  const double signed_s = direction < 0.0 ? -s : s;
  drive::move_along_arc(st, signed_s, curvature_per_m * signed_s);
  return {st.x_m, st.y_m};
}

// The first arc length where the disc collides, marching in 0.1 mm steps
// with disc_collides; where the clearance proves the disc cannot touch
// anything for a while (an arc is never shorter than its chord) it leaps
// ahead by that much. Returns length + 1 when the whole arc is free.
inline double marched_contact(const world::CollisionWorld& w, const world::Pose2& p, double curvature_per_m,
                              double direction, double length) {
  constexpr double step = 1e-4;
  double s = 0.0;
  while (s <= length) {
    const world::Point2 q = point_along(p, curvature_per_m, direction, s);
    if (disc_collides(w, q.x_m, q.y_m)) return s;
    s += std::max(step, clearance_m(w, q.x_m, q.y_m) - step);
  }
  const world::Point2 q = point_along(p, curvature_per_m, direction, length);
  return disc_collides(w, q.x_m, q.y_m) ? length : length + 1.0;
}

}  // namespace leadtime::testing
