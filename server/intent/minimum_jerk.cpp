#include "server/intent/minimum_jerk.hpp"

#include <algorithm>

namespace leadtime::intent {

double mj_shape(double tau) noexcept {
  const double t = std::clamp(tau, 0.0, 1.0);
  return t * t * t * (10.0 + t * (-15.0 + 6.0 * t));
}

double mj_shape_rate(double tau) noexcept {
  if (tau <= 0.0 || tau >= 1.0) return 0.0;
  const double u = tau * (1.0 - tau);
  return 30.0 * u * u;  // 30τ²(1 − τ)²
}

double mj_shape_accel(double tau) noexcept {
  if (tau <= 0.0 || tau >= 1.0) return 0.0;
  return tau * (60.0 + tau * (-180.0 + 120.0 * tau));
}

double mj_shape_jerk(double tau) noexcept {
  if (tau <= 0.0 || tau >= 1.0) return 0.0;
  return 60.0 + tau * (-360.0 + 360.0 * tau);
}

KinematicPoint evaluate(const MinimumJerk& mj, double t_s) noexcept {
  const double tau = (t_s - mj.start_s) / mj.duration_s;
  const Eigen::Vector3d d = mj.goal_m - mj.start_m;
  KinematicPoint k;
  k.position_m = mj.start_m + d * mj_shape(tau);
  k.velocity_mps = d * (mj_shape_rate(tau) / mj.duration_s);
  k.acceleration_mps2 = d * (mj_shape_accel(tau) / (mj.duration_s * mj.duration_s));
  k.jerk_mps3 = d * (mj_shape_jerk(tau) / (mj.duration_s * mj.duration_s * mj.duration_s));
  return k;
}

double tangential_speed_mps(const MinimumJerk& mj, double t_s) noexcept {
  return mj.distance_m() * mj_shape_rate((t_s - mj.start_s) / mj.duration_s) / mj.duration_s;
}

bool MinimumJerkSum::add(const Component& c) noexcept {
  if (size_ == component_limit || !(c.duration_s > 0.0)) return false;
  components_[size_++] = c;
  return true;
}

bool MinimumJerkSum::retarget(const Eigen::Vector3d& new_goal_m, double start_s, double duration_s) noexcept {
  return add(Component{new_goal_m - goal_m(), start_s, duration_s});
}

KinematicPoint MinimumJerkSum::evaluate(double t_s) const noexcept {
  KinematicPoint sum;
  sum.position_m = start_m_;
  for (std::size_t i = 0; i < size_; ++i) {
    const Component& c = components_[i];
    const KinematicPoint k =
        intent::evaluate(MinimumJerk{Eigen::Vector3d::Zero(), c.displacement_m, c.start_s, c.duration_s}, t_s);
    sum.position_m += k.position_m;
    sum.velocity_mps += k.velocity_mps;
    sum.acceleration_mps2 += k.acceleration_mps2;
    sum.jerk_mps3 += k.jerk_mps3;
  }
  return sum;
}

Eigen::Vector3d MinimumJerkSum::goal_m() const noexcept {
  Eigen::Vector3d g = start_m_;
  for (std::size_t i = 0; i < size_; ++i) g += components_[i].displacement_m;
  return g;
}

double MinimumJerkSum::end_s() const noexcept {
  if (size_ == 0) return 0.0;
  double end = components_[0].start_s + components_[0].duration_s;
  for (std::size_t i = 1; i < size_; ++i) end = std::max(end, components_[i].start_s + components_[i].duration_s);
  return end;
}

}  // namespace leadtime::intent
