#pragma once

// The obstacle force of thesis §3.3.2 (eq. 3.6–3.8). A command (v, κ) is an
// obstacle point when braking from v at a_brake along the arc of curvature κ
// (forwards for v > 0, backwards for v < 0) over s = v²/2a_brake (eq. 3.7)
// would touch the map grown by the robot radius. The field samples a grid of
// (v, κ) around the handle's command; per κ it walks outwards in v from the
// handle, both ways, up to the first obstacle point; each one found pushes
// the handle away with an inverse-square force in handle coordinates:
//   F = −k_obstacle Σ (p_i − p_handle) / |p_i − p_handle|³       (eq. 3.8)
//
// Unlike the thesis, which tested only where each braking arc ends, the whole
// arc is swept (world/arc_contact.hpp): a wall thinner than the gap between
// two stop points still counts. Per κ the free distance along the arc is
// found once, and every v of the column is decided by comparing its braking
// distance with it. Runs in the haptic loop: noexcept, no allocation.

#include <array>
#include <cstddef>
#include <cstdint>

#include "server/haptics/handle_mapping.hpp"
#include "shared/models/diff_drive.hpp"
#include "shared/world/collision_world.hpp"
#include "shared/world/geometry.hpp"

namespace leadtime::haptics {

struct ObstacleFieldParams {
  static constexpr std::size_t axis_limit = 64;  // samples per axis at most

  std::size_t speed_samples = 40;
  std::size_t curvature_samples = 40;
  // Full widths of the grid, centred on the handle's (v, κ).
  double speed_span_mps = drive::Params{}.max_speed_mps;
  double curvature_span_per_m = drive::Params{}.max_curvature_per_m;
  // The robot's command limits: samples beyond them are skipped.
  double max_speed_mps = drive::Params{}.max_speed_mps;
  double max_curvature_per_m = drive::Params{}.max_curvature_per_m;
  double brake_decel_mps2 = drive::Params{}.brake_decel_mps2;  // a_brake of eq. 3.7
  double k_obstacle_n_m2 = 2e-5;                               // eq. 3.8: one point 1 cm from the handle pushes 0.2 N
  // Closer points push as if this far (and weaker still when nearer): no 1/r² singularity.
  double min_distance_m = 0.003;
  HandleMapping mapping;

  // Spans, limits and braking from the robot's parameters.
  [[nodiscard]] static ObstacleFieldParams for_robot(const drive::Params& robot, const HandleMapping& mapping);
};

enum class SampleVerdict : std::uint8_t { untested, outside_limits, free, collides };

// What one computation sampled: the grid, each sample's verdict, and the
// obstacle points found (for drawing, thesis Fig. 3.7–3.8, and for tests).
struct ObstacleSamples {
  static constexpr std::size_t axis_limit = ObstacleFieldParams::axis_limit;
  std::size_t speed_samples = 0;
  std::size_t curvature_samples = 0;
  std::array<double, axis_limit> speed_mps{};
  std::array<double, axis_limit> curvature_per_m{};
  std::array<SampleVerdict, axis_limit * axis_limit> verdicts{};  // [curvature index · speed_samples + speed index]
  std::size_t collision_count = 0;
  std::array<drive::Command, 2 * axis_limit> collisions{};  // at most one per walk: two per curvature

  [[nodiscard]] SampleVerdict verdict(std::size_t speed_index, std::size_t curvature_index) const noexcept {
    return verdicts[curvature_index * speed_samples + speed_index];
  }
};

struct ObstacleForce {
  double fx_n = 0.0;  // handle x (curvature axis, eq. 3.1)
  double fy_n = 0.0;  // handle y (speed axis)
  std::size_t collision_points = 0;
  std::size_t samples_tested = 0;
};

class ObstacleField {
 public:
  // Keeps a reference to `world`, which must outlive the field. Throws
  // leadtime::Error naming the parameter that is out of range.
  ObstacleField(const world::CollisionWorld& world, const ObstacleFieldParams& params);

  // The obstacle force on a handle commanding `handle` for a robot at `robot`.
  // Fills `samples` when given.
  [[nodiscard]] ObstacleForce compute(const world::Pose2& robot, const drive::Command& handle,
                                      ObstacleSamples* samples = nullptr) const noexcept;

  // Every sample's verdict within the limits, not only those the walks reach.
  void classify(const world::Pose2& robot, const drive::Command& handle, ObstacleSamples& out) const noexcept;

  [[nodiscard]] const ObstacleFieldParams& params() const noexcept { return params_; }

 private:
  const world::CollisionWorld* world_;
  ObstacleFieldParams params_;
};

}  // namespace leadtime::haptics
