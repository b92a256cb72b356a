#include "robot_agent/vision/stereo_ball_tracker.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <random>

#include "robot_agent/vision/sim_stereo_rig.hpp"
#include "tests/support/sim_throws.hpp"

namespace leadtime::vision {
namespace {

using namespace std::chrono_literals;
using vision_test::BallisticThrow;

constexpr auto frame = 20ms;

class StereoBallTrackerSim : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    calibration_ = new StereoCalibration(vision_test::sim_calibration());
    rig_ = new SimStereoRig(*calibration_, vision_test::catching_scene());
  }
  static void TearDownTestSuite() {
    delete rig_;
    delete calibration_;
  }

  // Wholly inside both images (a ball cut by the border is not "in view").
  static bool in_view(const Eigen::Vector3d& p) {
    for (const Side side : {Side::left, Side::right}) {
      const auto px = rig_->geometry().project(side, p);
      if (!px) return false;
      const double r = rig_->geometry().camera(side).camera_matrix(0, 0) * 0.035 /
                           (rig_->geometry().camera(side).camera_T_room * p).z() +
                       2.0;
      if (px->x < r || px->y < r || px->x > 319 - r || px->y > 239 - r) return false;
    }
    return true;
  }

  static StereoCalibration* calibration_;
  static SimStereoRig* rig_;
};
StereoCalibration* StereoBallTrackerSim::calibration_ = nullptr;
SimStereoRig* StereoBallTrackerSim::rig_ = nullptr;

struct Errors {
  double sum2 = 0.0;
  double worst = 0.0;
  int n = 0;
  void add(double e) {
    sum2 += e * e;
    worst = std::max(worst, e);
    ++n;
  }
  [[nodiscard]] double rms() const { return n > 0 ? std::sqrt(sum2 / n) : 0.0; }
};

TEST_F(StereoBallTrackerSim, FollowsSimulatedThrowsFromTheLauncherToTheArm) {
  std::mt19937_64 rng(11);
  std::uniform_int_distribution<int> phase_us(0, 19999);
  constexpr int throws = 10;
  int in_view_frames = 0, detected = 0, in_flight_frames = 0, resting_frames = 0, resting_seen = 0;
  Errors all, near, far;  // near: within 3 m of the cameras
  Errors rest;            // the ball waiting in the launcher
  Errors expected;        // depth resolution at each fix's range
  std::chrono::nanoseconds worst_latency{0}, worst_start_error{0};
  for (int k = 0; k < throws; ++k) {
    StereoBallTracker tracker(*calibration_);
    const std::chrono::nanoseconds launch = 1s + std::chrono::microseconds(phase_us(rng));
    const BallisticThrow t = vision_test::random_throw(rng, launch);
    const BallPath path = t.path();
    bool started = false;
    std::uint64_t index = static_cast<std::uint64_t>(k) * 1000;
    for (auto time = launch - 400ms; time < launch + 1300ms; time += frame) {
      const auto truth = t.at(time);
      const StereoFrame f = rig_->render_pair(time, path, index++);
      const BallObservation seen = tracker.process(f.left, f.right, time);
      if (seen.room_p_m) {
        ASSERT_TRUE(seen.room_p_m->allFinite());
      }
      if (seen.flight_event == FlightEvent::throw_started) {
        EXPECT_FALSE(started) << "throw " << k << " started twice";
        started = true;
        worst_latency = std::max(worst_latency, time - launch);
        worst_start_error = std::max(worst_start_error, std::chrono::abs(seen.throw_start - launch));
      }
      if (!truth) continue;
      if (time < launch) {
        resting_frames += 1;
        resting_seen += seen.room_p_m.has_value();
        if (seen.room_p_m) rest.add((*seen.room_p_m - *truth).norm());
        continue;
      }
      // Past the arm, landed on its table, or not wholly in view.
      if (truth->x() < 0.0 || truth->z() < vision_test::table_top_m + t.radius_m || !in_view(*truth)) continue;
      ++in_view_frames;
      in_flight_frames += seen.in_flight();
      if (!seen.room_p_m) continue;
      ++detected;
      const double e = (*seen.room_p_m - *truth).norm();
      all.add(e);
      // What stereo can do here: depth z²/(f·b) per pixel of disparity, for
      // centroids good to 0.05 px in each image (0.071 px in disparity).
      const double z = (rig_->geometry().camera(Side::left).camera_T_room * *truth).z();
      expected.add(z * z / (rig_->geometry().rectified_focal_px() * rig_->geometry().baseline_m()) * 0.071);
      const double range_m = (rig_->geometry().camera(Side::left).camera_T_room * *truth).norm();
      (range_m < 3.0 ? near : far).add(e);
    }
    EXPECT_TRUE(started) << "throw " << k;
  }
  const double rate = 100.0 * detected / in_view_frames;
  std::printf(
      "[ figures ] %d simulated throws, %d in-view stereo pairs in flight: detected %.1f %%, "
      "triangulation error rms %.1f mm (worst %.1f mm; 0.05 px centroids predict %.1f mm), "
      "within 3 m %.1f mm rms, beyond %.1f mm rms; resting ball seen in %d of %d pairs, %.1f mm rms off\n",
      throws, in_view_frames, rate, 1e3 * all.rms(), 1e3 * all.worst, 1e3 * expected.rms(), 1e3 * near.rms(),
      1e3 * far.rms(), resting_seen, resting_frames, 1e3 * rest.rms());
  std::printf(
      "[ figures ] throw start declared at most %.0f ms after launch, launch time off by at most %.1f ms; "
      "in flight in %.1f %% of in-view pairs\n",
      std::chrono::duration<double, std::milli>(worst_latency).count(),
      std::chrono::duration<double, std::milli>(worst_start_error).count(), 100.0 * in_flight_frames / in_view_frames);
  EXPECT_GE(rate, 98.0);
  EXPECT_LT(all.rms(), expected.rms());
  EXPECT_LT(all.rms(), 0.012);
  EXPECT_LT(near.rms(), 0.003);
  EXPECT_LT(all.worst, 0.06);
  EXPECT_LT(rest.rms(), 0.010);
  EXPECT_GE(resting_seen, resting_frames * 98 / 100);
  EXPECT_LE(worst_latency, 3 * frame);
  EXPECT_LE(worst_start_error, 12ms);
  EXPECT_GE(100.0 * in_flight_frames / in_view_frames, 90.0);
}

TEST_F(StereoBallTrackerSim, NoBallNoDetectionEvenWithMagentaDistractorsInView) {
  StereoBallTracker tracker(*calibration_);
  BallDetector detector(calibration_->image_size);
  int distractor_seen = 0;
  for (std::uint64_t k = 0; k < 50; ++k) {
    const StereoFrame f = rig_->render_pair(20ms * static_cast<int>(k), {}, k);
    const BallObservation seen = tracker.process(f.left, f.right, f.time);
    EXPECT_FALSE(seen.room_p_m.has_value()) << "frame " << k;
    EXPECT_NE(seen.verdict, BallVerdict::seen);
    EXPECT_FALSE(seen.in_flight());
    // The magenta folder is there to be rejected, in both images.
    distractor_seen += detector.detect(f.left).verdict == Detection::implausible_blob &&
                       detector.detect(f.right).verdict == Detection::implausible_blob;
  }
  EXPECT_EQ(distractor_seen, 50);
  EXPECT_EQ(tracker.counts().seen, 0u);

  // And an empty room without distractors: nothing magenta at all.
  const SimStereoRig bare(*calibration_, vision_test::catching_scene(false));
  StereoBallTracker bare_tracker(*calibration_);
  for (std::uint64_t k = 0; k < 20; ++k) {
    const StereoFrame f = bare.render_pair(20ms * static_cast<int>(k), {}, k);
    EXPECT_EQ(bare_tracker.process(f.left, f.right, f.time).verdict, BallVerdict::not_in_left);
  }
}

TEST_F(StereoBallTrackerSim, ABallOnlyOneCameraSeesIsNoFix) {
  StereoBallTracker tracker(*calibration_);
  // Far to the right of the room: inside the right image, outside the left.
  const Eigen::Vector3d p(0.4, -1.2, 1.4);
  const auto in_right = rig_->geometry().project(Side::right, p);
  const auto in_left = rig_->geometry().project(Side::left, p);
  ASSERT_TRUE(in_right && in_right->x < 300.0);
  ASSERT_TRUE(!in_left || in_left->x > 330.0);
  const BallPath ball = [p](std::chrono::nanoseconds) { return std::optional(p); };
  const StereoFrame f = rig_->render_pair(0s, ball, 0);
  const BallObservation seen = tracker.process(f.left, f.right, f.time);
  EXPECT_FALSE(seen.room_p_m.has_value());
  EXPECT_EQ(seen.verdict, BallVerdict::not_in_left);
  // A ball, and a larger magenta blob 30 px above it in the left image only
  // (another ball, only the left camera sees): the pair on the same row wins.
  const Eigen::Vector3d q(2.5, 0.2, 1.5);
  const BallPath ball_q = [q](std::chrono::nanoseconds) { return std::optional(q); };
  StereoFrame g = rig_->render_pair(0s, ball_q, 1);
  const cv::Point2d q_left = *rig_->geometry().project(Side::left, q);
  cv::circle(g.left, cv::Point(static_cast<int>(q_left.x), static_cast<int>(q_left.y) - 30), 6,
             cv::Scalar(216, 41, 230), cv::FILLED, cv::LINE_AA);
  const BallObservation one = tracker.process(g.left, g.right, 20ms);
  ASSERT_TRUE(one.room_p_m.has_value());
  EXPECT_LT((*one.room_p_m - q).norm(), 0.05);
  EXPECT_LT(cv::norm(one.left_px - q_left), 0.5);
}

TEST_F(StereoBallTrackerSim, BadFramesAreNonDetectionsNotCrashes) {
  StereoBallTracker tracker(*calibration_);
  const StereoFrame f = rig_->render_pair(0s, {}, 0);
  for (const auto& [l, r] : {std::pair{cv::Mat(), cv::Mat()}, std::pair{f.left, cv::Mat(240, 320, CV_8UC1)},
                             std::pair{cv::Mat(480, 640, CV_8UC3), f.right}}) {
    const BallObservation seen = tracker.process(l, r, 0s);
    EXPECT_EQ(seen.verdict, BallVerdict::bad_frame);
    EXPECT_FALSE(seen.room_p_m.has_value());
  }
  EXPECT_EQ(tracker.counts().bad_frames, 3u);
}

}  // namespace
}  // namespace leadtime::vision
