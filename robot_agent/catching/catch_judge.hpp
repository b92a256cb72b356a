#pragma once

// Whether a throw was caught (docs/catching.md states the rule): the ball
// is caught when its centre passes through the can's opening — the disc of
// the rim, square to the can's axis — within (can radius − ball radius) of
// the axis, moving into the can. Whatever happens, the judge keeps the
// closest the ball's centre came to the opening's centre. Fed every
// simulation step with the ball and the can's pose; pure, noexcept.

#include <Eigen/Core>
#include <cstdint>
#include <limits>

#include "shared/models/arm_controller.hpp"

namespace leadtime::agent {

// The can's opening (rim centre, axis out of the opening), room frame.
using CanPose = models::CanPose;

enum class ThrowOutcome : std::uint8_t { in_flight, caught, missed };

class CatchJudge {
 public:
  CatchJudge(double can_radius_m, double ball_radius_m) noexcept;

  // A new throw: forget the last.
  void start() noexcept;

  // One step: the ball's centre moved from `from` to `to` while the can was
  // at `can` (the can's own motion within a step is neglected: 1 ms steps).
  ThrowOutcome observe(const Eigen::Vector3d& from_m, const Eigen::Vector3d& to_m, const CanPose& can) noexcept;

  // The throw is over without a catch (the ball passed the arm or fell).
  void end_missed() noexcept;

  [[nodiscard]] ThrowOutcome outcome() const noexcept { return outcome_; }
  [[nodiscard]] double closest_m() const noexcept { return closest_m_; }

 private:
  double clearance_m_;  // can radius − ball radius: how far off the axis the centre may pass
  ThrowOutcome outcome_ = ThrowOutcome::in_flight;
  double closest_m_ = std::numeric_limits<double>::infinity();
};

}  // namespace leadtime::agent
