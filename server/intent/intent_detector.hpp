#pragma once

// Catch-intent detection (thesis §4.1.1, §4.4.3; docs/catching.md,
// assistance system C): the operator means to catch when the predicted
// endpoint of their reach comes within a threshold (10 cm by default) of
// the ball's expected trajectory. The trajectory is a plain sequence of
// timed points (the server's ball prediction, sampled); only its part from
// now on counts — the ball cannot be caught where it has already been.
//
// noexcept, no allocation: usable every haptic cycle.

#include <Eigen/Core>
#include <span>

#include "server/intent/endpoint_predictor.hpp"

namespace leadtime::intent {

struct TimedPoint {
  double time_s = 0.0;  // steady clock, increasing along the trajectory
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
};

// Where the rest of a trajectory passes closest to a point.
struct TrajectoryProximity {
  bool valid = false;       // false: fewer than 2 points, or the trajectory ends before now
  double distance_m = 0.0;  // from the point to the closest point of the trajectory
  Eigen::Vector3d closest_m = Eigen::Vector3d::Zero();
  double closest_time_s = 0.0;
  double remaining_distance_m = 0.0;  // along the path, from the ball now to the closest point
  double remaining_time_s = 0.0;      // until the ball is there
};

// The closest approach of the trajectory's part after now_s (interpolated
// linearly between points) to point_m.
[[nodiscard]] TrajectoryProximity closest_approach(std::span<const TimedPoint> trajectory,
                                                   const Eigen::Vector3d& point_m, double now_s) noexcept;

struct IntentParams {
  double threshold_m = 0.10;
};

// Throws leadtime::Error naming the field at fault.
void validate(const IntentParams& params);

struct IntentDecision {
  bool catch_attempt = false;        // latched from the first detection until reset()
  double detected_at_s = 0.0;        // valid when catch_attempt
  TrajectoryProximity at_detection;  // the proximity that fired
  TrajectoryProximity now;           // this update's (invalid without a prediction)
};

class IntentDetector {
 public:
  explicit IntentDetector(const IntentParams& params = {});  // validates

  // One update: the latest endpoint prediction against the ball's expected
  // trajectory, at now_s.
  [[nodiscard]] IntentDecision update(const EndpointPrediction& prediction, std::span<const TimedPoint> trajectory,
                                      double now_s) noexcept;
  // A new throw.
  void reset() noexcept { decision_ = IntentDecision{}; }

  [[nodiscard]] const IntentDecision& decision() const noexcept { return decision_; }

 private:
  IntentParams params_;
  IntentDecision decision_;
};

}  // namespace leadtime::intent
