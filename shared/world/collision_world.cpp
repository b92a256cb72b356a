#include "shared/world/collision_world.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "shared/core/error.hpp"

namespace leadtime::world {
namespace {

std::uint32_t index(std::size_t i) noexcept {
  return static_cast<std::uint32_t>(i);
}

double distance_to_band(const CollisionWorld::Band& b, const Point2& p) noexcept {
  const double dx = p.x_m - b.ax_m;
  const double dy = p.y_m - b.ay_m;
  const double along = std::clamp(dx * b.ex + dy * b.ey, 0.0, b.length_m);
  return std::hypot(dx - along * b.ex, dy - along * b.ey);
}

}  // namespace

CollisionWorld::CollisionWorld(const WorldMap& map, double robot_radius_m) : radius_m_(robot_radius_m) {
  if (!std::isfinite(robot_radius_m) || robot_radius_m < 0.0) {
    throw Error("robot radius " + std::to_string(robot_radius_m) + " m: must be zero or positive");
  }
  names_.push_back(map.room.name);
  room_ = map.room.outline;
  // Each wall is a body of its own: a room's walls surround every start, so
  // one bounding circle for all of them would cull nothing.
  for (std::size_t i = 0; i < room_.size(); ++i) {
    const Point2 edge[] = {room_[i], room_[(i + 1) % room_.size()]};
    add_outline_body(BodyKind::wall, edge, 0);
  }
  for (const Entity& e : map.entities) {
    if (!e.is_obstacle()) continue;
    names_.push_back(e.name);
    const std::uint32_t name = index(names_.size() - 1);
    if (e.footprint.kind == Footprint::Kind::circle) {
      const double r = e.footprint.radius_m + radius_m_;
      const std::uint32_t d = index(discs_.size());
      discs_.push_back({e.footprint.centre.x_m, e.footprint.centre.y_m, r});
      const std::uint32_t b = index(bands_.size());
      const std::uint32_t v = index(vertices_.size());
      bodies_.push_back(
          {BodyKind::circle, e.footprint.centre.x_m, e.footprint.centre.y_m, r, d, d + 1, b, b, v, v, name});
    } else {
      add_outline_body(BodyKind::polygon, e.footprint.vertices, name);
    }
  }
}

void CollisionWorld::add_outline_body(BodyKind kind, std::span<const Point2> outline, std::uint32_t name) {
  Body body{};
  body.kind = kind;
  body.name = name;
  body.disc_begin = index(discs_.size());
  body.band_begin = index(bands_.size());
  body.vertex_begin = index(vertices_.size());
  double lo_x = std::numeric_limits<double>::infinity(), hi_x = -lo_x, lo_y = lo_x, hi_y = -lo_x;
  for (const Point2& p : outline) {
    lo_x = std::min(lo_x, p.x_m);
    hi_x = std::max(hi_x, p.x_m);
    lo_y = std::min(lo_y, p.y_m);
    hi_y = std::max(hi_y, p.y_m);
  }
  body.x_m = 0.5 * (lo_x + hi_x);
  body.y_m = 0.5 * (lo_y + hi_y);
  double far = 0.0;
  for (const Point2& p : outline) far = std::max(far, std::hypot(p.x_m - body.x_m, p.y_m - body.y_m));
  body.bound_m = far + radius_m_;
  // A wall is one edge, not a closed outline.
  const std::size_t edges = kind == BodyKind::wall ? 1 : outline.size();
  for (std::size_t i = 0; i < edges; ++i) {
    const Point2& a = outline[i];
    const Point2& b = outline[(i + 1) % outline.size()];
    const double len = std::hypot(b.x_m - a.x_m, b.y_m - a.y_m);
    bands_.push_back({a.x_m, a.y_m, (b.x_m - a.x_m) / len, (b.y_m - a.y_m) / len, len});
    // End caps: with R = 0 a capsule is its edge and needs none.
    if (radius_m_ > 0.0) discs_.push_back({a.x_m, a.y_m, radius_m_});
  }
  if (kind == BodyKind::wall && radius_m_ > 0.0) discs_.push_back({outline[1].x_m, outline[1].y_m, radius_m_});
  if (kind == BodyKind::polygon) vertices_.insert(vertices_.end(), outline.begin(), outline.end());
  body.disc_end = index(discs_.size());
  body.band_end = index(bands_.size());
  body.vertex_end = index(vertices_.size());
  bodies_.push_back(body);
}

double CollisionWorld::clearance_to(const Body& b, const Point2& p) const noexcept {
  if (b.kind == BodyKind::circle) {
    const Disc& d = discs_[b.disc_begin];
    return std::hypot(p.x_m - d.x_m, p.y_m - d.y_m) - d.radius_m;
  }
  double edge = std::numeric_limits<double>::infinity();
  for (std::uint32_t i = b.band_begin; i < b.band_end; ++i) edge = std::min(edge, distance_to_band(bands_[i], p));
  if (b.kind == BodyKind::polygon &&
      inside_polygon(p, std::span(vertices_).subspan(b.vertex_begin, b.vertex_end - b.vertex_begin))) {
    return -edge - radius_m_;
  }
  return edge - radius_m_;
}

double CollisionWorld::clearance_to_outside(const Point2& p) const noexcept {
  if (inside_polygon(p, room_)) return std::numeric_limits<double>::infinity();
  return -distance_to_outline(p, room_) - radius_m_;
}

double clearance_m(const CollisionWorld& world, double x_m, double y_m) noexcept {
  const Point2 p{x_m, y_m};
  double best = world.clearance_to_outside(p);
  for (const auto& b : world.bodies()) {
    // No point in this body is nearer than its bounding circle.
    if (std::hypot(x_m - b.x_m, y_m - b.y_m) - b.bound_m >= best) continue;
    best = std::min(best, world.clearance_to(b, p));
  }
  return best;
}

bool disc_collides(const CollisionWorld& world, double x_m, double y_m) noexcept {
  const Point2 p{x_m, y_m};
  if (world.clearance_to_outside(p) < -contact_tolerance_m) return true;
  for (const auto& b : world.bodies()) {
    const double dx = x_m - b.x_m;
    const double dy = y_m - b.y_m;
    if (dx * dx + dy * dy >= b.bound_m * b.bound_m) continue;
    if (world.clearance_to(b, p) < -contact_tolerance_m) return true;
  }
  return false;
}

std::string_view nearest_thing(const CollisionWorld& world, double x_m, double y_m) noexcept {
  const Point2 p{x_m, y_m};
  double best = world.clearance_to_outside(p);
  std::string_view name = world.room_name();
  for (const auto& b : world.bodies()) {
    const double c = world.clearance_to(b, p);
    if (c < best) {
      best = c;
      name = world.name_of(b);
    }
  }
  return name;
}

}  // namespace leadtime::world
