#pragma once

// How far can the robot go along a constant-curvature arc before its disc
// touches something? Solved analytically against the grown map's pieces (arc
// vs circle, arc vs the offset lines of each edge capsule), so a thin wall
// cannot be jumped over the way sampling the arc's end point would.
//
// Each piece is intersected in the start's frame with the arc written in its
// tangent-half-angle parameter τ = (2/κ)·tan(κs/2), the arc point then being
// (τ, κτ²/2) / (1 + κ²τ²/4): both tests become quadratics in τ that reduce
// to the straight-line ones as κ → 0, with one atan at the end to get back
// the distance s. Only crossings into a piece count, so a robot touching a
// wall may still back away from it.

#include <array>
#include <cstddef>
#include <cstdint>

#include "shared/world/collision_world.hpp"
#include "shared/world/geometry.hpp"

namespace leadtime::world {

// The arcs from one start: the broad phase (bodies whose bounding circle is
// within `reach_m` of the start) and the start's own collision test, done
// once and shared by every query from there. Lives on the stack; no
// allocation.
class ArcFan {
 public:
  static constexpr std::size_t body_limit = 256;  // beyond: every body is tried, still correct

  ArcFan(const CollisionWorld& world, const Pose2& start, double reach_m) noexcept;

  [[nodiscard]] bool start_collides() const noexcept { return start_collides_; }
  // The bodies the queries try: all of the world's once more than body_limit are in reach.
  [[nodiscard]] std::size_t bodies_in_reach() const noexcept { return near_count_; }
  [[nodiscard]] double reach_m() const noexcept { return reach_m_; }

  // The arc length [m] the robot can travel from the start along curvature
  // κ (positive turns left), forwards (direction > 0) or backwards (< 0),
  // before touching anything: max_length_m when it stays free (lengths are cut
  // to the reach), 0 when it already collides.
  [[nodiscard]] double first_contact_distance(double curvature_per_m, double direction,
                                              double max_length_m) const noexcept;

 private:
  const CollisionWorld* world_;
  Pose2 start_;
  double cos_h_, sin_h_;
  double reach_m_;
  bool start_collides_ = false;
  bool all_bodies_ = false;  // more than body_limit in reach
  struct Near {
    double x_m, y_m;  // the body's centre in the start's frame
    double gap_m;     // from the start to its bounding circle (negative inside)
    std::uint32_t body;
  };
  std::size_t near_count_ = 0;
  std::array<Near, body_limit> near_;  // sorted by gap; left uninitialised beyond near_count_
};

// One query: an ArcFan with the arc's own length as its reach.
[[nodiscard]] double first_contact_distance(const CollisionWorld& world, const Pose2& start, double curvature_per_m,
                                            double direction, double max_length_m) noexcept;

}  // namespace leadtime::world
