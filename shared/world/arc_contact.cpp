#include "shared/world/arc_contact.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace leadtime::world {
namespace {

constexpr double inf = std::numeric_limits<double>::infinity();
constexpr double nan = std::numeric_limits<double>::quiet_NaN();
// Curvatures below this are straight lines (the arc's sagitta over 10 m is
// under a nanometre).
constexpr double straight_per_m = 1e-11;
// A crossing this little behind the start is the start touching a piece's
// surface: contact now if the robot sets off inwards, none if it sets off
// outwards (not a crossing a whole turn later).
constexpr double behind_is_now_m = 1e-6;

// τ of an entering crossing, with a start on the surface resolved by the
// direction the robot sets off in.
double settle(double tau, bool sets_off_inwards) noexcept {
  if (tau < 0.0 && tau >= -behind_is_now_m) return sets_off_inwards ? 0.0 : nan;
  return tau;
}

// The earliest crossing found so far, in τ. The first half turn is τ ≥ 0
// (increasing with s from 0 to ∞ at s = π/|κ|); the second half is τ < 0
// (from −∞ to 0 at a full turn), reached only when the arc is that long.
class Earliest {
 public:
  Earliest(double abs_kappa, double length_m) noexcept
      : abs_kappa_(abs_kappa),
        length_m_(length_m),
        wraps_(abs_kappa * length_m > std::numbers::pi),
        first_limit_(wraps_             ? inf
                     : abs_kappa == 0.0 ? length_m
                                        : 2.0 / abs_kappa * std::tan(0.5 * abs_kappa * length_m)) {}

  // True when a crossing at τ would be the earliest so far within the length.
  [[nodiscard]] bool improves(double tau) const noexcept {
    if (tau >= 0.0) return tau < first_ && tau <= first_limit_;
    return wraps_ && first_ == inf && tau < second_;
  }
  void take(double tau) noexcept {
    (tau >= 0.0 ? first_ : second_) = tau;
    double s = 0.0;
    if (first_ < inf) {
      s = abs_kappa_ == 0.0 ? first_ : 2.0 / abs_kappa_ * std::atan(0.5 * abs_kappa_ * first_);
    } else {
      s = 2.0 / abs_kappa_ * (std::numbers::pi + std::atan(0.5 * abs_kappa_ * second_));
    }
    distance_m_ = std::min(s, length_m_);
  }
  // The arc length to the earliest contact so far (the whole length if none):
  // no point of the arc before it is farther than that from the start.
  [[nodiscard]] double distance_m() const noexcept { return distance_m_; }

 private:
  double abs_kappa_;
  double length_m_;
  bool wraps_;
  double first_limit_;
  double first_ = inf;
  double second_ = 0.0;
  double distance_m_ = length_m_;
};

// Where the arc enters the circle of radius r centred at (qx, qy) in the
// arc's frame (start at the origin heading +x, turning with κ), or NaN.
// |p(τ) − q|² − r² has the sign of Aτ² − 2qxτ + D; the entering root is the
// one where that falls.
double circle_entry(double kappa, double qx, double qy, double r) noexcept {
  const double d = qx * qx + qy * qy - r * r;
  const double a = 1.0 - kappa * qy + 0.25 * kappa * kappa * d;
  const double disc = qx * qx - a * d;
  if (!(disc > 0.0)) return nan;  // misses, or only grazes
  const double sq = std::sqrt(disc);
  // At the start the distance to the centre changes at the rate −qx.
  if (qx > 0.0) return settle(d / (qx + sq), true);
  return a != 0.0 ? settle((qx - sq) / a, false) : nan;
}

// The point of the arc at τ.
Point2 arc_point(double kappa, double tau) noexcept {
  const double w = 1.0 / (1.0 + 0.25 * kappa * kappa * tau * tau);
  return {tau * w, 0.5 * kappa * tau * tau * w};
}

// The arc's crossings into the capsule of radius r around the edge from a
// along the unit vector e for `length`: through the offset line on either
// side, where p·m − h (m the edge's normal, h its offset) has the sign of
// ατ² + mx·τ − h.
void band_entries(double kappa, double ax, double ay, double ex, double ey, double length, double r,
                  Earliest& best) noexcept {
  constexpr double end_slack_m = 1e-9;  // with r = 0 a crossing through a vertex must not slip between two edges
  const double mx = -ey;
  const double my = ex;
  const double c = ax * mx + ay * my;
  for (const double side : {1.0, -1.0}) {
    const double h = c + side * r;
    const double alpha = kappa * (0.5 * my - 0.25 * h * kappa);
    const double disc = mx * mx + 4.0 * alpha * h;
    if (!(disc > 0.0)) continue;
    const double sq = std::sqrt(disc);
    // At the start p·m changes at the rate mx.
    double tau = nan;
    if (side > 0.0) {  // from the +m side: the quadratic falls through zero
      tau = mx < 0.0       ? settle(2.0 * h / (mx - sq), true)
            : alpha != 0.0 ? settle((-mx - sq) / (2.0 * alpha), false)
                           : nan;
    } else {  // from the −m side: it rises through zero
      tau = mx > 0.0       ? settle(2.0 * h / (mx + sq), true)
            : alpha != 0.0 ? settle((-mx + sq) / (2.0 * alpha), false)
                           : nan;
    }
    if (!best.improves(tau)) continue;
    const Point2 p = arc_point(kappa, tau);
    const double along = (p.x_m - ax) * ex + (p.y_m - ay) * ey;
    if (along < -end_slack_m || along > length + end_slack_m) continue;
    best.take(tau);
  }
}

}  // namespace

ArcFan::ArcFan(const CollisionWorld& world, const Pose2& start, double reach_m) noexcept
    : world_(&world),
      start_(start),
      cos_h_(std::cos(start.heading_rad)),
      sin_h_(std::sin(start.heading_rad)),
      reach_m_(std::max(0.0, reach_m)) {
  const Point2 p{start.x_m, start.y_m};
  start_collides_ = world.clearance_to_outside(p) < -contact_tolerance_m;
  const auto bodies = world.bodies();
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    const auto& b = bodies[i];
    const double dx = b.x_m - p.x_m;
    const double dy = b.y_m - p.y_m;
    const double within = reach_m_ + b.bound_m;
    const double d2 = dx * dx + dy * dy;
    if (d2 > within * within) continue;
    if (!start_collides_ && d2 < b.bound_m * b.bound_m) {
      start_collides_ = world.clearance_to(b, p) < -contact_tolerance_m;
    }
    if (near_count_ == body_limit) {
      all_bodies_ = true;
      continue;
    }
    // Kept in the start's frame, nearest bounding circle first.
    Near n{dx * cos_h_ + dy * sin_h_, -dx * sin_h_ + dy * cos_h_, std::sqrt(d2) - b.bound_m,
           static_cast<std::uint32_t>(i)};
    std::size_t k = near_count_++;
    for (; k > 0 && near_[k - 1].gap_m > n.gap_m; --k) near_[k] = near_[k - 1];
    near_[k] = n;
  }
  if (all_bodies_) near_count_ = bodies.size();
}

double ArcFan::first_contact_distance(double curvature_per_m, double direction, double max_length_m) const noexcept {
  if (!(max_length_m > 0.0) || start_collides_) return 0.0;
  const double length = std::min(max_length_m, reach_m_);
  const double kappa = std::abs(curvature_per_m) < straight_per_m ? 0.0 : curvature_per_m;
  // Backwards along κ is forwards along κ in the start's frame mirrored front to back.
  const double mirror = direction < 0.0 ? -1.0 : 1.0;
  Earliest best(std::abs(kappa), length);
  // The start's frame: x along the heading (mirrored when backing), y to the left.
  const auto local = [&](double x, double y) {
    const double dx = x - start_.x_m;
    const double dy = y - start_.y_m;
    return Point2{mirror * (dx * cos_h_ + dy * sin_h_), -dx * sin_h_ + dy * cos_h_};
  };
  const double r = world_->robot_radius_m();
  const auto bodies = world_->bodies();
  const auto discs = world_->discs();
  const auto bands = world_->bands();
  for (std::size_t k = 0; k < near_count_; ++k) {
    Near n;
    if (all_bodies_) {
      const Point2 c = local(bodies[k].x_m, bodies[k].y_m);
      n = {mirror * c.x_m, c.y_m, std::hypot(c.x_m, c.y_m) - bodies[k].bound_m, static_cast<std::uint32_t>(k)};
    } else {
      n = near_[k];
    }
    // An arc is never shorter than its chord: a body farther away than the
    // earliest contact so far cannot come earlier, nor (sorted) can any after it.
    if (n.gap_m > best.distance_m()) {
      if (all_bodies_) continue;
      break;
    }
    const auto& body = bodies[n.body];
    const double cx = mirror * n.x_m;
    // Broad phase: skip a body whose bounding circle the arc enters no earlier than the best so far.
    if (n.gap_m > 0.0 && !best.improves(circle_entry(kappa, cx, n.y_m, body.bound_m))) continue;
    for (std::uint32_t i = body.disc_begin; i < body.disc_end; ++i) {
      const Point2 q = local(discs[i].x_m, discs[i].y_m);
      const double tau = circle_entry(kappa, q.x_m, q.y_m, discs[i].radius_m);
      if (best.improves(tau)) best.take(tau);
    }
    for (std::uint32_t i = body.band_begin; i < body.band_end; ++i) {
      const auto& b = bands[i];
      const Point2 a = local(b.ax_m, b.ay_m);
      const double ex = mirror * (b.ex * cos_h_ + b.ey * sin_h_);
      const double ey = -b.ex * sin_h_ + b.ey * cos_h_;
      band_entries(kappa, a.x_m, a.y_m, ex, ey, b.length_m, r, best);
    }
  }
  return best.distance_m();
}

double first_contact_distance(const CollisionWorld& world, const Pose2& start, double curvature_per_m, double direction,
                              double max_length_m) noexcept {
  return ArcFan(world, start, max_length_m).first_contact_distance(curvature_per_m, direction, max_length_m);
}

}  // namespace leadtime::world
