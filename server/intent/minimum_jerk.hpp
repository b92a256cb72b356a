#pragma once

// The minimum-jerk (MJ) model of a human reach (thesis §4.1.1, eq. 4.3):
//   x(t) = x0 + (xT − x0)·(10τ³ − 15τ⁴ + 6τ⁵),  τ = (t − t0)/T,
// straight in Cartesian space with a bell-shaped tangential speed whose peak,
// at mid-time, is 1.875·D/T (D = |xT − x0|). Outside [t0, t0 + T] the hand
// rests (at x0 before, at xT after).
//
// A reach whose goal changes in mid-motion is a superposition (Flash and
// Henis 1991): each corrective sub-movement is a new MJ with zero initial
// position, velocity and acceleration whose displacement is added to the old
// goal. MinimumJerkSum holds such a sum in fixed storage, so evaluating it
// never allocates.
//
// Units: metres, seconds; time on the caller's steady clock.

#include <Eigen/Core>
#include <array>
#include <cstddef>

namespace leadtime::intent {

// The peak of the normalised MJ speed profile ds/dτ, reached at τ = 0.5.
inline constexpr double mj_peak_speed_factor = 1.875;

// The normalised MJ shape and its τ-derivatives, clamped to [0, 1] (zero
// derivatives outside the movement).
[[nodiscard]] double mj_shape(double tau) noexcept;        // s(τ) = 10τ³ − 15τ⁴ + 6τ⁵
[[nodiscard]] double mj_shape_rate(double tau) noexcept;   // s'(τ) = 30τ² − 60τ³ + 30τ⁴
[[nodiscard]] double mj_shape_accel(double tau) noexcept;  // s''(τ) = 60τ − 180τ² + 120τ³
[[nodiscard]] double mj_shape_jerk(double tau) noexcept;   // s'''(τ) = 60 − 360τ + 360τ²

struct KinematicPoint {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d acceleration_mps2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d jerk_mps3 = Eigen::Vector3d::Zero();
};

// One MJ movement from start_m at start_s to goal_m at start_s + duration_s.
struct MinimumJerk {
  Eigen::Vector3d start_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d goal_m = Eigen::Vector3d::Zero();
  double start_s = 0.0;
  double duration_s = 1.0;  // > 0

  [[nodiscard]] double end_s() const noexcept { return start_s + duration_s; }
  [[nodiscard]] double distance_m() const noexcept { return (goal_m - start_m).norm(); }
  // 1.875·D/T, at start_s + duration_s/2.
  [[nodiscard]] double peak_speed_mps() const noexcept { return mj_peak_speed_factor * distance_m() / duration_s; }
};

[[nodiscard]] KinematicPoint evaluate(const MinimumJerk& mj, double t_s) noexcept;
// |ẋ(t)|: the bell-shaped tangential speed profile.
[[nodiscard]] double tangential_speed_mps(const MinimumJerk& mj, double t_s) noexcept;

// A sum of MJ sub-movements on top of a resting start point. Each component
// is a displacement with zero initial position, velocity and acceleration;
// the goal is the start plus all displacements.
class MinimumJerkSum {
 public:
  static constexpr std::size_t component_limit = 8;

  struct Component {
    Eigen::Vector3d displacement_m = Eigen::Vector3d::Zero();
    double start_s = 0.0;
    double duration_s = 1.0;
  };

  MinimumJerkSum() = default;
  explicit MinimumJerkSum(const Eigen::Vector3d& start_m) noexcept : start_m_(start_m) {}

  // The first reach (or any sub-movement) given by its own displacement.
  // False (and nothing added) when full or duration_s ≤ 0.
  [[nodiscard]] bool add(const Component& c) noexcept;
  // Flash–Henis: a correction from the current goal to new_goal_m, starting
  // at start_s; its displacement is new_goal_m − goal(). Same refusals.
  [[nodiscard]] bool retarget(const Eigen::Vector3d& new_goal_m, double start_s, double duration_s) noexcept;

  [[nodiscard]] KinematicPoint evaluate(double t_s) const noexcept;
  [[nodiscard]] Eigen::Vector3d goal_m() const noexcept;
  // When the last component ends; 0 when there is none (the sum rests).
  [[nodiscard]] double end_s() const noexcept;

  [[nodiscard]] const Eigen::Vector3d& start_m() const noexcept { return start_m_; }
  [[nodiscard]] std::size_t size() const noexcept { return size_; }
  [[nodiscard]] const Component& operator[](std::size_t i) const noexcept { return components_[i]; }
  void clear(const Eigen::Vector3d& start_m) noexcept {
    start_m_ = start_m;
    size_ = 0;
  }

 private:
  Eigen::Vector3d start_m_ = Eigen::Vector3d::Zero();
  std::array<Component, component_limit> components_{};
  std::size_t size_ = 0;
};

}  // namespace leadtime::intent
