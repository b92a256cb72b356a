#include "web/bridge/sim_device.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "shared/core/error.hpp"

namespace leadtime::bridge {
namespace {

using std::chrono::nanoseconds;

double seconds(nanoseconds t) noexcept { return std::chrono::duration<double>(t).count(); }

AnchorSample offset(AnchorSample a, const Eigen::Vector3d& centre_m) noexcept {
  a.position_m += centre_m;
  return a;
}

}  // namespace

SimDevice::SimDevice(SimParams params, HandScript script) : params_(std::move(params)), script_(std::move(script)) {
  const auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  const auto non_negative = [](double v) { return std::isfinite(v) && v >= 0.0; };
  if (!positive(params_.mass_kg)) throw Error("sim device: mass must be positive");
  if (!positive(params_.force_limit_n)) throw Error("sim device: force limit must be positive");
  if (params_.max_substep <= nanoseconds{0}) throw Error("sim device: sub-step must be positive");
  if (!non_negative(params_.friction_n_s_per_m) || !non_negative(params_.hand_stiffness_n_per_m) ||
      !non_negative(params_.hand_damping_n_s_per_m) || !non_negative(params_.stop_stiffness_n_per_m) ||
      !non_negative(params_.stop_damping_n_s_per_m)) {
    throw Error("sim device: friction, hand and end-stop gains must be finite and not negative");
  }
  if (!(params_.workspace.max_m.array() > params_.workspace.min_m.array()).all()) {
    throw Error("sim device: the workspace box is empty");
  }
  info_.backend = "sim";
  std::ostringstream model;
  model << "Leadtime simulated handle (" << params_.mass_kg << " kg, script " << script_.name() << ")";
  info_.model = model.str();
  info_.force_limit_n = params_.force_limit_n;
  info_.workspace = params_.workspace;
  info_.renders_force = true;
  info_.simulated = true;
  anchor_ = offset(script_.at(0.0), params_.workspace.centre_m());
  position_m_ = anchor_.position_m;
}

Eigen::Vector3d SimDevice::hand_force_n(const AnchorSample& a, const Eigen::Vector3d& x,
                                        const Eigen::Vector3d& v) const noexcept {
  return params_.hand_stiffness_n_per_m * (a.position_m - x) + params_.hand_damping_n_s_per_m * (a.velocity_mps - v);
}

Eigen::Vector3d SimDevice::hand_force_n() const noexcept { return hand_force_n(anchor_, position_m_, velocity_mps_); }

Eigen::Vector3d SimDevice::stop_force_n(const Eigen::Vector3d& x, const Eigen::Vector3d& v) const noexcept {
  Eigen::Vector3d f = Eigen::Vector3d::Zero();
  for (int i = 0; i < 3; ++i) {
    const double above_m = x[i] - params_.workspace.max_m[i];
    const double below_m = params_.workspace.min_m[i] - x[i];
    if (above_m > 0.0) f[i] = -params_.stop_stiffness_n_per_m * above_m - params_.stop_damping_n_s_per_m * std::max(0.0, v[i]);
    if (below_m > 0.0) f[i] = params_.stop_stiffness_n_per_m * below_m - params_.stop_damping_n_s_per_m * std::min(0.0, v[i]);
  }
  return f;
}

void SimDevice::substep(double h_s, double t_end_s) noexcept {
  // Forces at the start of the step, anchor at its end (the hand leads).
  const Eigen::Vector3d v0 = velocity_mps_;
  const AnchorSample anchor = offset(script_.at(t_end_s), params_.workspace.centre_m());
  const Eigen::Vector3d hand = hand_force_n(anchor, position_m_, v0);
  const Eigen::Vector3d friction = -params_.friction_n_s_per_m * v0;
  const Eigen::Vector3d stops = stop_force_n(position_m_, v0);
  const Eigen::Vector3d total = device_force_n_ + hand + friction + stops;
  velocity_mps_ = v0 + (h_s / params_.mass_kg) * total;
  position_m_ += h_s * velocity_mps_;
  const Eigen::Vector3d mean_v = 0.5 * (v0 + velocity_mps_);
  energy_.device_work_j += h_s * device_force_n_.dot(mean_v);
  energy_.hand_work_j += h_s * hand.dot(mean_v);
  energy_.friction_work_j += h_s * friction.dot(mean_v);
  energy_.stop_work_j += h_s * stops.dot(mean_v);
  anchor_ = anchor;
}

DeviceState SimDevice::read(nanoseconds now) noexcept {
  if (!started_) {
    started_ = true;
    start_ = now;
    time_ = now;
  }
  // Sub-steps end on exact nanosecond times, so no rounding error accumulates.
  while (time_ < now) {
    const nanoseconds end = std::min(now, time_ + params_.max_substep);
    substep(seconds(end - time_), seconds(end - start_));
    time_ = end;
  }
  energy_.kinetic_j = 0.5 * params_.mass_kg * velocity_mps_.squaredNorm();
  DeviceState s;
  s.position_m = position_m_;
  s.velocity_mps = velocity_mps_;
  s.buttons = 0;
  s.engaged = true;  // the scripted hand never lets go
  return s;
}

void SimDevice::apply_force(const Eigen::Vector3d& force_n) noexcept {
  device_force_n_ = force_n.allFinite() ? force_n : Eigen::Vector3d::Zero();
}

}  // namespace leadtime::bridge
