#include "server/experiments/course_monitor.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>

namespace leadtime::server::experiments {

using std::chrono::nanoseconds;

namespace {

double seconds(nanoseconds d) { return std::chrono::duration<double>(d).count(); }

double wrapped(double angle_rad) { return std::remainder(angle_rad, 2.0 * std::numbers::pi); }

nanoseconds between(nanoseconds a, nanoseconds b, double f) {
  return a + nanoseconds(static_cast<std::int64_t>(std::llround(f * static_cast<double>((b - a).count()))));
}

// Four decimals: a tenth of a millimetre, a tenth of a millisecond.
double rounded(double v) { return std::round(v * 1e4) / 1e4; }

}  // namespace

std::string CourseResult::outcome_json() const {
  nlohmann::json j{{"completed", completed},
                   {"course_time_s", completed ? nlohmann::json(rounded(course_time_s)) : nlohmann::json(nullptr)},
                   {"departure_s", rounded(departure_s)},
                   {"collisions", collisions},
                   {"closest_m", rounded(closest_m)},
                   {"closest_to", closest_to},
                   {"path_m", rounded(path_m)},
                   {"pose_source", pose_source}};
  if (!reason.empty()) j["reason"] = reason;
  return j.dump();
}

CourseMonitor::CourseMonitor(world::Course course, const world::CollisionWorld& world, CourseParams params)
    : course_(std::move(course)), world_(world), params_(params) {
  start_side_sign_ = side(course_.start.x_m, course_.start.y_m) < 0.0 ? -1.0 : 1.0;
}

double CourseMonitor::side(double x_m, double y_m) const noexcept {
  const double dx = course_.finish_b.x_m - course_.finish_a.x_m;
  const double dy = course_.finish_b.y_m - course_.finish_a.y_m;
  return start_side_sign_ * (dx * (y_m - course_.finish_a.y_m) - dy * (x_m - course_.finish_a.x_m));
}

bool CourseMonitor::at_start(const CoursePose& p) const noexcept {
  return std::hypot(p.x_m - course_.start.x_m, p.y_m - course_.start.y_m) <= params_.start_radius_m &&
         std::abs(wrapped(p.heading_rad - course_.start.heading_rad)) <= params_.start_heading_tolerance_rad &&
         std::abs(p.speed_mps) < params_.stopped_speed_mps;
}

void CourseMonitor::begin(nanoseconds now) {
  running_ = true;
  go_ = now;
  first_.reset();
  last_.reset();
  departed_at_.reset();
  crossed_at_.reset();
  contacts_ = 0;
  in_contact_ = false;
  closest_m_ = 0.0;
  path_m_ = 0.0;
}

void CourseMonitor::follow(const CoursePose& from, const CoursePose& to) {
  const double dx = to.x_m - from.x_m;
  const double dy = to.y_m - from.y_m;
  const double length = std::hypot(dx, dy);
  path_m_ += length;

  if (!departed_at_) {
    const double d0 = std::hypot(from.x_m - first_->x_m, from.y_m - first_->y_m);
    const double d1 = std::hypot(to.x_m - first_->x_m, to.y_m - first_->y_m);
    if (d1 > params_.departure_m) {
      const double f = d1 > d0 ? std::clamp((params_.departure_m - d0) / (d1 - d0), 0.0, 1.0) : 1.0;
      departed_at_ = between(from.measured_at, to.measured_at, f);
    }
  }

  // The gap to everything, every path step along the way (both ends included once).
  const auto steps = static_cast<int>(std::ceil(length / params_.path_step_m));
  for (int i = 1; i <= std::max(steps, 1); ++i) {
    const double f = static_cast<double>(i) / std::max(steps, 1);
    const double x = from.x_m + f * dx;
    const double y = from.y_m + f * dy;
    const double gap = world::clearance_m(world_, x, y);
    if (gap < closest_m_) {
      closest_m_ = gap;
      closest_x_m_ = x;
      closest_y_m_ = y;
    }
    if (gap < 0.0 && !in_contact_) {
      in_contact_ = true;
      ++contacts_;
    } else if (gap > params_.contact_release_m) {
      in_contact_ = false;
    }
  }

  if (!crossed_at_) {
    const double s0 = side(from.x_m, from.y_m);
    const double s1 = side(to.x_m, to.y_m);
    if (s0 > 0.0 && s1 <= 0.0) {
      const double f = s0 / (s0 - s1);
      const double qx = from.x_m + f * dx - course_.finish_a.x_m;
      const double qy = from.y_m + f * dy - course_.finish_a.y_m;
      const double lx = course_.finish_b.x_m - course_.finish_a.x_m;
      const double ly = course_.finish_b.y_m - course_.finish_a.y_m;
      const double along = (qx * lx + qy * ly) / (lx * lx + ly * ly);
      if (along >= 0.0 && along <= 1.0) crossed_at_ = between(from.measured_at, to.measured_at, f);
    }
  }
}

std::optional<CourseResult> CourseMonitor::update(const CoursePose& p, nanoseconds now) {
  if (!running_) return std::nullopt;
  if (!first_) {
    first_ = p;
    last_ = p;
    closest_m_ = world::clearance_m(world_, p.x_m, p.y_m);
    closest_x_m_ = p.x_m;
    closest_y_m_ = p.y_m;
    in_contact_ = closest_m_ < 0.0;
    return check_time(now);
  }
  if (p.measured_at <= last_->measured_at) return check_time(now);  // late or repeated: the path has moved on
  follow(*last_, p);
  last_ = p;
  if (crossed_at_) return finish(true, "");
  return check_time(now);
}

std::optional<CourseResult> CourseMonitor::check_time(nanoseconds now) {
  if (!running_ || now - go_ <= params_.time_limit) return std::nullopt;
  return finish(false, "did not cross the finish line within " +
                           std::to_string(static_cast<long long>(std::llround(seconds(params_.time_limit)))) + " s");
}

CourseResult CourseMonitor::finish(bool completed, std::string reason) {
  running_ = false;
  CourseResult r;
  r.completed = completed;
  r.reason = std::move(reason);
  const bool truth = first_ && first_->ground_truth;
  r.pose_source = !first_ ? "none" : truth ? "ground_truth" : "measured";
  if (first_) {
    const nanoseconds left = departed_at_.value_or(first_->measured_at);
    r.departure_s = seconds(left - first_->measured_at);
    if (completed) r.course_time_s = seconds(*crossed_at_ - left);
    r.collisions = truth ? last_->collisions - first_->collisions : contacts_;
    r.closest_m = closest_m_;
    r.closest_to = std::string(world::nearest_thing(world_, closest_x_m_, closest_y_m_));
    r.path_m = path_m_;
  }
  return r;
}

}  // namespace leadtime::server::experiments
