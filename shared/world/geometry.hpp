#pragma once

// Plane geometry for the world map: points, poses and the few polygon tests
// the map loader and the collision world need. World frame as in the drive
// model: x forward at heading 0, y to the left, angles counter-clockwise.

#include <cstddef>
#include <span>

namespace leadtime::world {

struct Point2 {
  double x_m = 0.0;
  double y_m = 0.0;
};

struct Pose2 {
  double x_m = 0.0;
  double y_m = 0.0;
  double heading_rad = 0.0;
};

// `local` (in the frame of `pose`: x along its heading) in the world frame.
[[nodiscard]] Point2 to_world(const Pose2& pose, const Point2& local) noexcept;

// Twice the signed area: positive when the vertices run counter-clockwise.
[[nodiscard]] double twice_signed_area(std::span<const Point2> polygon) noexcept;

// Distance from `p` to the segment a–b (a point when a == b).
[[nodiscard]] double distance_to_segment(const Point2& p, const Point2& a, const Point2& b) noexcept;

// Distance from `p` to the nearest edge of the closed outline `polygon`.
[[nodiscard]] double distance_to_outline(const Point2& p, std::span<const Point2> polygon) noexcept;

// Even-odd rule; a point exactly on an edge may go either way.
[[nodiscard]] bool inside_polygon(const Point2& p, std::span<const Point2> polygon) noexcept;

// True when the closed segments a–b and c–d share a point.
[[nodiscard]] bool segments_touch(const Point2& a, const Point2& b, const Point2& c, const Point2& d) noexcept;

// True when the segments cross at a single point inside both (not at an end,
// not overlapping along a line).
[[nodiscard]] bool segments_cross(const Point2& a, const Point2& b, const Point2& c, const Point2& d) noexcept;

}  // namespace leadtime::world
