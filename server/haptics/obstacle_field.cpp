#include "server/haptics/obstacle_field.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "shared/core/error.hpp"
#include "shared/world/arc_contact.hpp"

namespace leadtime::haptics {
namespace {

// The sampling grid around the handle's command.
struct Grid {
  const ObstacleFieldParams& p;
  double v0, k0, dv, dk;

  Grid(const ObstacleFieldParams& params, const drive::Command& handle) noexcept
      : p(params),
        v0(handle.speed_mps),
        k0(handle.curvature_per_m),
        dv(params.speed_span_mps / static_cast<double>(params.speed_samples - 1)),
        dk(params.curvature_span_per_m / static_cast<double>(params.curvature_samples - 1)) {}

  [[nodiscard]] double speed(std::size_t i) const noexcept {
    return v0 + (static_cast<double>(i) - 0.5 * static_cast<double>(p.speed_samples - 1)) * dv;
  }
  [[nodiscard]] double curvature(std::size_t j) const noexcept {
    return k0 + (static_cast<double>(j) - 0.5 * static_cast<double>(p.curvature_samples - 1)) * dk;
  }
  [[nodiscard]] bool speed_allowed(double v) const noexcept { return std::abs(v) <= p.max_speed_mps; }
  [[nodiscard]] bool curvature_allowed(double k) const noexcept { return std::abs(k) <= p.max_curvature_per_m; }
  [[nodiscard]] double braking_m(double v) const noexcept { return v * v / (2.0 * p.brake_decel_mps2); }
  // The fastest allowed sample of the grid forwards (> 0) and backwards (< 0).
  [[nodiscard]] double fastest_forward() const noexcept {
    return std::clamp(speed(p.speed_samples - 1), 0.0, p.max_speed_mps);
  }
  [[nodiscard]] double fastest_backward() const noexcept { return std::clamp(-speed(0), 0.0, p.max_speed_mps); }
};

// One curvature of the grid: the free distance along its arc, each way, found
// once when first needed, decides every speed.
class Column {
 public:
  Column(const world::ArcFan& fan, const Grid& g, double kappa) noexcept : fan_(fan), g_(g), kappa_(kappa) {}

  [[nodiscard]] bool collides(double v) noexcept {
    if (v == 0.0) return false;
    double& free = v > 0.0 ? forward_free_m_ : backward_free_m_;
    if (free < 0.0) {
      const double longest = g_.braking_m(v > 0.0 ? g_.fastest_forward() : g_.fastest_backward());
      free = fan_.first_contact_distance(kappa_, v > 0.0 ? 1.0 : -1.0, longest);
    }
    return g_.braking_m(v) > free;
  }

 private:
  const world::ArcFan& fan_;
  const Grid& g_;
  double kappa_;
  double forward_free_m_ = -1.0;  // not yet known
  double backward_free_m_ = -1.0;
};

void start_samples(const Grid& g, ObstacleSamples& out) noexcept {
  out.speed_samples = g.p.speed_samples;
  out.curvature_samples = g.p.curvature_samples;
  for (std::size_t i = 0; i < g.p.speed_samples; ++i) out.speed_mps[i] = g.speed(i);
  for (std::size_t j = 0; j < g.p.curvature_samples; ++j) out.curvature_per_m[j] = g.curvature(j);
  std::fill_n(out.verdicts.begin(), g.p.speed_samples * g.p.curvature_samples, SampleVerdict::untested);
  out.collision_count = 0;
}

double reach_of(const Grid& g) noexcept {
  return g.braking_m(std::max(g.fastest_forward(), g.fastest_backward()));
}

void check(bool ok, const std::string& what) {
  if (!ok) throw Error("obstacle field: " + what);
}

}  // namespace

ObstacleFieldParams ObstacleFieldParams::for_robot(const drive::Params& robot, const HandleMapping& mapping) {
  ObstacleFieldParams p;
  p.speed_span_mps = p.max_speed_mps = robot.max_speed_mps;
  p.curvature_span_per_m = p.max_curvature_per_m = robot.max_curvature_per_m;
  p.brake_decel_mps2 = robot.brake_decel_mps2;
  p.mapping = mapping;
  return p;
}

ObstacleField::ObstacleField(const world::CollisionWorld& world, const ObstacleFieldParams& params)
    : world_(&world), params_(params) {
  const auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  const std::string limit = std::to_string(ObstacleFieldParams::axis_limit);
  check(params.speed_samples >= 2 && params.speed_samples <= ObstacleFieldParams::axis_limit,
        "speed_samples " + std::to_string(params.speed_samples) + " must be within 2.." + limit);
  check(params.curvature_samples >= 2 && params.curvature_samples <= ObstacleFieldParams::axis_limit,
        "curvature_samples " + std::to_string(params.curvature_samples) + " must be within 2.." + limit);
  check(positive(params.speed_span_mps), "speed_span_mps must be positive");
  check(positive(params.curvature_span_per_m), "curvature_span_per_m must be positive");
  check(positive(params.max_speed_mps), "max_speed_mps must be positive");
  check(positive(params.max_curvature_per_m), "max_curvature_per_m must be positive");
  check(positive(params.brake_decel_mps2), "brake_decel_mps2 must be positive");
  check(std::isfinite(params.k_obstacle_n_m2) && params.k_obstacle_n_m2 >= 0.0,
        "k_obstacle_n_m2 must be zero or positive");
  check(positive(params.min_distance_m), "min_distance_m must be positive");
  check(positive(params.mapping.speed_scale_m_per_mps), "mapping speed_scale_m_per_mps must be positive");
  check(positive(params.mapping.curvature_scale_m_per_inv_m), "mapping curvature_scale_m_per_inv_m must be positive");
}

ObstacleForce ObstacleField::compute(const world::Pose2& robot, const drive::Command& handle,
                                     ObstacleSamples* samples) const noexcept {
  const Grid g(params_, handle);
  if (samples != nullptr) start_samples(g, *samples);
  const world::ArcFan fan(*world_, robot, reach_of(g));
  const HandlePoint at = params_.mapping.to_handle(handle);
  const std::size_t nv = params_.speed_samples;
  const std::size_t first_up = nv / 2;  // the walk up starts at the first sample at or above the handle's speed
  ObstacleForce f;
  const auto mark = [&](std::size_t i, std::size_t j, SampleVerdict v) {
    if (samples != nullptr) samples->verdicts[j * nv + i] = v;
  };
  for (std::size_t j = 0; j < params_.curvature_samples; ++j) {
    const double kappa = g.curvature(j);
    if (!g.curvature_allowed(kappa)) {
      for (std::size_t i = 0; i < nv; ++i) mark(i, j, SampleVerdict::outside_limits);
      continue;
    }
    Column column(fan, g, kappa);
    // Outwards from the handle's speed, up then down, to the first collision each way.
    const auto push_from = [&](double v) {
      // Eq. 3.8: pushed away from the obstacle point, in handle coordinates.
      const HandlePoint q = params_.mapping.to_handle(v, kappa);
      const double dx = q.x_m - at.x_m;
      const double dy = q.y_m - at.y_m;
      const double r = std::max(std::sqrt(dx * dx + dy * dy), params_.min_distance_m);
      const double scale = params_.k_obstacle_n_m2 / (r * r * r);
      f.fx_n -= scale * dx;
      f.fy_n -= scale * dy;
      if (samples != nullptr) samples->collisions[samples->collision_count++] = drive::Command{v, kappa};
      ++f.collision_points;
    };
    const auto walk = [&](std::size_t i) {
      const double v = g.speed(i);
      if (!g.speed_allowed(v)) {
        mark(i, j, SampleVerdict::outside_limits);
        return false;
      }
      ++f.samples_tested;
      if (!column.collides(v)) {
        mark(i, j, SampleVerdict::free);
        return false;
      }
      mark(i, j, SampleVerdict::collides);
      push_from(v);
      return true;
    };
    // A handle already inside an obstacle region (its own command collides)
    // must be pushed out toward standstill, never deeper. Braking distance
    // grows with |v|, so every sample further from standstill collides too:
    // the first one the outward walk meets is the obstacle point (even past
    // the speed limit, where no command goes but the region goes on), and
    // toward standstill the samples of the region the handle is in are not.
    const double v0 = handle.speed_mps;
    const bool inside = column.collides(v0);
    const auto in_own_region = [&](std::size_t i) {
      const double v = g.speed(i);
      return v * v0 > 0.0 && std::abs(v) < std::abs(v0) && g.speed_allowed(v) && column.collides(v);
    };
    const auto walk_toward_standstill = [&](std::size_t i) {
      if (inside && in_own_region(i)) {
        mark(i, j, SampleVerdict::collides);
        ++f.samples_tested;
        return false;
      }
      return walk(i);
    };
    const auto walk_away = [&](std::size_t i) {
      if (!inside || g.speed_allowed(g.speed(i))) return walk(i);
      push_from(g.speed(i));
      return true;
    };
    for (std::size_t i = first_up; i < nv; ++i) {
      if (v0 > 0.0 ? walk_away(i) : walk_toward_standstill(i)) break;
    }
    for (std::size_t i = first_up; i-- > 0;) {
      if (v0 > 0.0 ? walk_toward_standstill(i) : walk_away(i)) break;
    }
  }
  return f;
}

void ObstacleField::classify(const world::Pose2& robot, const drive::Command& handle,
                             ObstacleSamples& out) const noexcept {
  const Grid g(params_, handle);
  start_samples(g, out);
  const world::ArcFan fan(*world_, robot, reach_of(g));
  const std::size_t nv = params_.speed_samples;
  for (std::size_t j = 0; j < params_.curvature_samples; ++j) {
    const double kappa = g.curvature(j);
    Column column(fan, g, kappa);
    for (std::size_t i = 0; i < nv; ++i) {
      const double v = g.speed(i);
      SampleVerdict verdict = SampleVerdict::outside_limits;
      if (g.curvature_allowed(kappa) && g.speed_allowed(v)) {
        verdict = column.collides(v) ? SampleVerdict::collides : SampleVerdict::free;
      }
      out.verdicts[j * nv + i] = verdict;
    }
  }
}

}  // namespace leadtime::haptics
