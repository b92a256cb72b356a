#pragma once

// The world map grown by the robot radius R (thesis §3.3.2: the robot is a
// disc, so "the disc touches a thing" is "its centre is inside the thing grown
// by R"). A circle grows to a circle of r + R; a polygon to its interior plus
// a capsule of radius R around every edge; a wall (a room edge) to its
// capsule, and everything outside the room is solid too. Built once from a
// map (this may allocate); every query is noexcept and allocation-free.
//
// The grown shapes are kept as pieces the arc queries intersect analytically
// (arc_contact.hpp): discs (grown circles and the capsules' end caps) and
// bands (edges; a capsule's sides lie at ±R from its edge), grouped into
// bodies with a bounding circle each for the broad phase.

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "shared/world/geometry.hpp"
#include "shared/world/world_map.hpp"

namespace leadtime::world {

// A centre closer than this inside a grown shape is touching, not colliding:
// a robot stopped at its contact point may still drive away.
inline constexpr double contact_tolerance_m = 1e-9;

class CollisionWorld {
 public:
  struct Disc {
    double x_m, y_m, radius_m;
  };
  // The edge from (ax, ay) along the unit vector (ex, ey) for length_m.
  struct Band {
    double ax_m, ay_m, ex, ey, length_m;
  };
  enum class BodyKind : std::uint8_t { circle, polygon, wall };
  struct Body {
    BodyKind kind;
    double x_m, y_m, bound_m;  // bounding circle of the grown shape
    std::uint32_t disc_begin, disc_end;
    std::uint32_t band_begin, band_end;
    std::uint32_t vertex_begin, vertex_end;  // polygon: its outline, for the inside test
    std::uint32_t name;                      // index into names()
  };

  // Throws leadtime::Error when the radius is negative or not finite.
  CollisionWorld(const WorldMap& map, double robot_radius_m);

  [[nodiscard]] double robot_radius_m() const noexcept { return radius_m_; }
  [[nodiscard]] std::span<const Body> bodies() const noexcept { return bodies_; }
  [[nodiscard]] std::span<const Disc> discs() const noexcept { return discs_; }
  [[nodiscard]] std::span<const Band> bands() const noexcept { return bands_; }
  [[nodiscard]] std::string_view name_of(const Body& b) const noexcept { return names_[b.name]; }
  [[nodiscard]] std::string_view room_name() const noexcept { return names_.front(); }

  // Signed distance from a centre at p to the surface of one grown body
  // (negative inside), and the same for the solid outside the room.
  [[nodiscard]] double clearance_to(const Body& b, const Point2& p) const noexcept;
  [[nodiscard]] double clearance_to_outside(const Point2& p) const noexcept;

 private:
  void add_outline_body(BodyKind kind, std::span<const Point2> outline, std::uint32_t name);

  double radius_m_;
  std::vector<Body> bodies_;
  std::vector<Disc> discs_;
  std::vector<Band> bands_;
  std::vector<Point2> vertices_;
  std::vector<Point2> room_;
  std::vector<std::string> names_;  // names_[0] is the room's
};

// Signed distance from the robot's centre at (x, y) to the nearest grown
// shape's surface: the robot disc's gap to the nearest thing, negative when
// it overlaps one.
[[nodiscard]] double clearance_m(const CollisionWorld& world, double x_m, double y_m) noexcept;

// True when the robot disc centred at (x, y) overlaps a thing or a wall (by
// more than contact_tolerance_m) or lies outside the room.
[[nodiscard]] bool disc_collides(const CollisionWorld& world, double x_m, double y_m) noexcept;

// The name of the thing nearest to a robot at (x, y): the room's for a wall.
[[nodiscard]] std::string_view nearest_thing(const CollisionWorld& world, double x_m, double y_m) noexcept;

}  // namespace leadtime::world
