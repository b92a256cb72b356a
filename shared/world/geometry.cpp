#include "shared/world/geometry.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace leadtime::world {
namespace {

// Positive when a→b→c turns left.
double cross(const Point2& a, const Point2& b, const Point2& c) noexcept {
  return (b.x_m - a.x_m) * (c.y_m - a.y_m) - (b.y_m - a.y_m) * (c.x_m - a.x_m);
}

int sign(double v) noexcept {
  return (v > 0.0) - (v < 0.0);
}

// c lies within the bounding box of a–b (used once a, b, c are known collinear).
bool within_box(const Point2& a, const Point2& b, const Point2& c) noexcept {
  return std::min(a.x_m, b.x_m) <= c.x_m && c.x_m <= std::max(a.x_m, b.x_m) && std::min(a.y_m, b.y_m) <= c.y_m &&
         c.y_m <= std::max(a.y_m, b.y_m);
}

}  // namespace

Point2 to_world(const Pose2& pose, const Point2& local) noexcept {
  const double c = std::cos(pose.heading_rad);
  const double s = std::sin(pose.heading_rad);
  return {pose.x_m + c * local.x_m - s * local.y_m, pose.y_m + s * local.x_m + c * local.y_m};
}

double twice_signed_area(std::span<const Point2> polygon) noexcept {
  double sum = 0.0;
  for (std::size_t i = 0, n = polygon.size(); i < n; ++i) {
    const Point2& a = polygon[i];
    const Point2& b = polygon[(i + 1) % n];
    sum += a.x_m * b.y_m - b.x_m * a.y_m;
  }
  return sum;
}

double distance_to_segment(const Point2& p, const Point2& a, const Point2& b) noexcept {
  const double ex = b.x_m - a.x_m;
  const double ey = b.y_m - a.y_m;
  const double len2 = ex * ex + ey * ey;
  double t = 0.0;
  if (len2 > 0.0) t = std::clamp(((p.x_m - a.x_m) * ex + (p.y_m - a.y_m) * ey) / len2, 0.0, 1.0);
  return std::hypot(p.x_m - (a.x_m + t * ex), p.y_m - (a.y_m + t * ey));
}

double distance_to_outline(const Point2& p, std::span<const Point2> polygon) noexcept {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0, n = polygon.size(); i < n; ++i) {
    best = std::min(best, distance_to_segment(p, polygon[i], polygon[(i + 1) % n]));
  }
  return best;
}

bool inside_polygon(const Point2& p, std::span<const Point2> polygon) noexcept {
  bool inside = false;
  for (std::size_t i = 0, n = polygon.size(), j = n - 1; i < n; j = i++) {
    const Point2& a = polygon[i];
    const Point2& b = polygon[j];
    if ((a.y_m > p.y_m) != (b.y_m > p.y_m)) {
      const double x_at = a.x_m + (p.y_m - a.y_m) * (b.x_m - a.x_m) / (b.y_m - a.y_m);
      if (p.x_m < x_at) inside = !inside;
    }
  }
  return inside;
}

bool segments_touch(const Point2& a, const Point2& b, const Point2& c, const Point2& d) noexcept {
  const int d1 = sign(cross(c, d, a));
  const int d2 = sign(cross(c, d, b));
  const int d3 = sign(cross(a, b, c));
  const int d4 = sign(cross(a, b, d));
  if (d1 * d2 < 0 && d3 * d4 < 0) return true;
  return (d1 == 0 && within_box(c, d, a)) || (d2 == 0 && within_box(c, d, b)) || (d3 == 0 && within_box(a, b, c)) ||
         (d4 == 0 && within_box(a, b, d));
}

bool segments_cross(const Point2& a, const Point2& b, const Point2& c, const Point2& d) noexcept {
  return sign(cross(c, d, a)) * sign(cross(c, d, b)) < 0 && sign(cross(a, b, c)) * sign(cross(a, b, d)) < 0;
}

}  // namespace leadtime::world
