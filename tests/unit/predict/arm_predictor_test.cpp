#include "server/predict/arm_predictor.hpp"

#include <gtest/gtest.h>

#include <memory>

#include "tests/support/catching_arm.hpp"

namespace leadtime::predict {
namespace {

using namespace std::chrono_literals;
using std::chrono::nanoseconds;

models::ArmPlacement catching_room_arm() { return testing::catching_room_placement(); }

// A target in front of the shoulder the arm reaches.
Eigen::Vector3d reachable_target(const models::ArmPlacement& p) {
  return p.room_T_base * (models::shoulder_in_base(*p.arm) + Eigen::Vector3d(0.5, 0.2, 0.15));
}

TEST(ArmPredictor, RunsTheArmControllerAsTheArmWouldInOneMillisecondSteps) {
  const auto placement = catching_room_arm();
  auto predictor = std::make_unique<ArmPredictor>(placement, models::ArmControllerParams{}, 10s);
  models::ArmController arm(placement, models::ArmControllerParams{});
  predictor->command(models::ArmControl::target, reachable_target(placement));
  arm.command(models::ArmControl::target, reachable_target(placement));
  // Advanced in uneven ticks, the model still steps 1 ms at a time, as the arm does.
  nanoseconds t = 10s;
  for (int i = 0; i < 500; ++i) {
    t += i % 3 == 0 ? 3ms : 1ms;
    predictor->advance_to(t);
  }
  for (nanoseconds a = 10s; a < t; a += 1ms) arm.step(1ms);
  EXPECT_EQ(predictor->model_time(), t);
  EXPECT_NEAR((predictor->predicted_rad() - arm.state().q_rad).norm(), 0.0, 1e-12);
  EXPECT_GT((arm.state().q_rad - placement.arm->home_rad).norm(), 0.1) << "it moved";
}

TEST(ArmPredictor, TheModelsPastPoseIsInterpolatedAndAMeasurementCorrectsItsPresent) {
  const auto placement = catching_room_arm();
  auto predictor = std::make_unique<ArmPredictor>(placement, models::ArmControllerParams{}, 10s);
  predictor->command(models::ArmControl::target, reachable_target(placement));
  predictor->advance_to(10s + 100ms);
  const auto a = predictor->model_at(10s + 40ms);
  const auto b = predictor->model_at(10s + 41ms);
  const auto mid = predictor->model_at(10s + 40ms + 500us);
  ASSERT_TRUE(a && b && mid);
  EXPECT_NEAR((*mid - 0.5 * (*a + *b)).norm(), 0.0, 1e-12);
  EXPECT_FALSE(predictor->model_at(10s - 1ms)) << "before the model began";
  EXPECT_FALSE(predictor->model_at(10s + 101ms)) << "after its present";

  // The arm is 0.02 rad further on every joint than the model was at 40 ms.
  const models::JointVector measured = *a + models::JointVector::Constant(0.02);
  const models::JointVector model_now = predictor->model().state().q_rad;
  ASSERT_TRUE(predictor->on_measurement(10s + 40ms, measured));
  EXPECT_NEAR((predictor->correction_rad() - models::JointVector::Constant(0.02)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((predictor->predicted_rad() - (model_now + models::JointVector::Constant(0.02))).norm(), 0.0, 1e-12);
  // A measurement the history does not reach changes nothing.
  EXPECT_FALSE(predictor->on_measurement(10s + 200ms, measured));
  EXPECT_NEAR((predictor->correction_rad() - models::JointVector::Constant(0.02)).norm(), 0.0, 1e-12);
}

TEST(ArmPredictor, AShrinkingTauVHoldsTheModelAndALongGapIsJumped) {
  const auto placement = catching_room_arm();
  auto predictor = std::make_unique<ArmPredictor>(placement, models::ArmControllerParams{}, 10s);
  predictor->advance_to(10s + 50ms);
  predictor->advance_to(10s + 30ms);
  EXPECT_EQ(predictor->model_time(), 10s + 50ms);
  predictor->advance_to(10s + 50ms + ArmPredictor::max_catch_up + 1ms);
  EXPECT_EQ(predictor->model_time(), 10s + 50ms + ArmPredictor::max_catch_up + 1ms);
  // The history spans the jump: nothing is invented in it, the pose held.
  EXPECT_TRUE(predictor->model_at(10s + 500ms));
}

}  // namespace
}  // namespace leadtime::predict
