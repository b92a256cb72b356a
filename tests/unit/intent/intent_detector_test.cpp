#include "server/intent/intent_detector.hpp"

#include <gtest/gtest.h>

#include <vector>

#include "shared/core/error.hpp"

namespace leadtime::intent {
namespace {

// A straight ball path along −x at 6 m/s through (0.45, −0.1, 1.35) at
// t = 0.8 s, sampled every 10 ms from t = 0.
std::vector<TimedPoint> straight_path() {
  std::vector<TimedPoint> path;
  for (int k = 0; k <= 100; ++k) {
    const double t = 0.01 * k;
    path.push_back({t, Eigen::Vector3d(0.45 + 6.0 * (0.8 - t), -0.1, 1.35)});
  }
  return path;
}

EndpointPrediction predicted(const Eigen::Vector3d& endpoint) {
  EndpointPrediction p;
  p.status = PredictionStatus::available;
  p.endpoint_m = endpoint;
  return p;
}

TEST(ClosestApproach, DistanceTimeAndRemainingPathToTheClosestPoint) {
  const std::vector<TimedPoint> path = straight_path();
  // 8 cm beside the path where the ball is at 0.7 s.
  const TrajectoryProximity c = closest_approach(path, Eigen::Vector3d(1.05, -0.02, 1.35), 0.5);
  ASSERT_TRUE(c.valid);
  EXPECT_NEAR(c.distance_m, 0.08, 1e-9);
  EXPECT_NEAR(c.closest_time_s, 0.7, 1e-9);
  EXPECT_NEAR(c.remaining_time_s, 0.2, 1e-9);
  EXPECT_NEAR(c.remaining_distance_m, 1.2, 1e-9);  // 0.2 s at 6 m/s
  EXPECT_LT((c.closest_m - Eigen::Vector3d(1.05, -0.1, 1.35)).norm(), 1e-9);
}

TEST(ClosestApproach, OnlyThePathStillAheadCounts) {
  const std::vector<TimedPoint> path = straight_path();
  // A point the ball passed at 0.3 s: from 0.5 s on the closest is where
  // the ball is now.
  const TrajectoryProximity c = closest_approach(path, Eigen::Vector3d(3.45, -0.1, 1.35), 0.5);
  ASSERT_TRUE(c.valid);
  EXPECT_NEAR(c.distance_m, 1.2, 1e-9);
  EXPECT_NEAR(c.remaining_time_s, 0.0, 1e-9);
  EXPECT_NEAR(c.remaining_distance_m, 0.0, 1e-9);
  EXPECT_FALSE(closest_approach(path, Eigen::Vector3d::Zero(), 1.5).valid);  // the path is over
  EXPECT_FALSE(closest_approach(std::span<const TimedPoint>(path.data(), 1), Eigen::Vector3d::Zero(), 0.0).valid);
}

TEST(IntentDetector, FiresWithinTheThresholdAndLatches) {
  const std::vector<TimedPoint> path = straight_path();
  IntentDetector d;                                                                                // 10 cm
  EXPECT_FALSE(d.update(predicted(Eigen::Vector3d(0.45, 0.02, 1.35)), path, 0.55).catch_attempt);  // 12 cm off
  const IntentDecision hit = d.update(predicted(Eigen::Vector3d(0.45, -0.02, 1.35)), path, 0.56);  // 8 cm
  ASSERT_TRUE(hit.catch_attempt);
  EXPECT_DOUBLE_EQ(hit.detected_at_s, 0.56);
  EXPECT_NEAR(hit.at_detection.distance_m, 0.08, 1e-9);
  EXPECT_NEAR(hit.at_detection.remaining_time_s, 0.24, 1e-9);
  EXPECT_NEAR(hit.at_detection.remaining_distance_m, 1.44, 1e-9);
  // Latched: a later miss does not undo it, and the first detection stays.
  const IntentDecision later = d.update(predicted(Eigen::Vector3d(0.45, 0.3, 1.35)), path, 0.6);
  EXPECT_TRUE(later.catch_attempt);
  EXPECT_DOUBLE_EQ(later.detected_at_s, 0.56);
  EXPECT_NEAR(later.now.distance_m, 0.4, 1e-9);
  d.reset();
  EXPECT_FALSE(d.decision().catch_attempt);
}

TEST(IntentDetector, NoPredictionNoDetection) {
  const std::vector<TimedPoint> path = straight_path();
  IntentDetector d(IntentParams{0.5});
  EndpointPrediction none = predicted(Eigen::Vector3d(0.45, -0.1, 1.35));
  none.status = PredictionStatus::before_peak;
  const IntentDecision r = d.update(none, path, 0.5);
  EXPECT_FALSE(r.catch_attempt);
  EXPECT_FALSE(r.now.valid);
}

TEST(IntentDetector, ThresholdIsValidated) {
  EXPECT_THROW(IntentDetector(IntentParams{0.0}), Error);
  EXPECT_THROW(IntentDetector(IntentParams{-0.1}), Error);
}

}  // namespace
}  // namespace leadtime::intent
