#include "robot_agent/vision/sim_stereo_rig.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <random>

#include "robot_agent/vision/ball_detector.hpp"
#include "tests/support/sim_throws.hpp"

namespace leadtime::vision {
namespace {

using namespace std::chrono_literals;

class BallVisionSimCamera : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    rig_ = new SimStereoRig(vision_test::sim_calibration(), vision_test::catching_scene());
  }
  static void TearDownTestSuite() {
    delete rig_;
    rig_ = nullptr;
  }
  static BallPath still(const Eigen::Vector3d& p) {
    return [p](std::chrono::nanoseconds) { return std::optional(p); };
  }
  static SimStereoRig* rig_;
};
SimStereoRig* BallVisionSimCamera::rig_ = nullptr;

TEST_F(BallVisionSimCamera, FramesAre320x240BgrAndRepeatable) {
  const auto ball = still({2.0, 0.0, 1.5});
  const cv::Mat a = rig_->render(Side::left, 1s, ball, 7);
  EXPECT_EQ(a.size(), cv::Size(320, 240));
  EXPECT_EQ(a.type(), CV_8UC3);
  EXPECT_EQ(cv::norm(a, rig_->render(Side::left, 1s, ball, 7), cv::NORM_INF), 0.0);  // same seed, same frame
  const cv::Mat next = rig_->render(Side::left, 1s, ball, 8);
  EXPECT_GT(cv::norm(a, next, cv::NORM_L1) / a.total() / 3, 1.0);  // fresh noise each frame
  const cv::Mat right = rig_->render(Side::right, 1s, ball, 7);
  EXPECT_GT(cv::norm(a, right, cv::NORM_L1) / a.total() / 3, 1.0);
}

TEST_F(BallVisionSimCamera, TheRoomIsUnevenlyLit) {
  const cv::Mat f = rig_->render(Side::left, 0s, {}, 0);
  cv::Mat grey;
  f.convertTo(grey, CV_32FC3);
  const auto mean_of = [&](cv::Rect r) { return cv::mean(grey(r)); };
  // Brightness of 40×40 blocks of the room: the lights, their fall-off
  // towards the launcher and the lens's vignette make them far from equal.
  double darkest = 1e9, brightest = 0.0;
  for (int v = 0; v + 40 <= 240; v += 40)
    for (int u = 0; u + 40 <= 320; u += 40) {
      const cv::Scalar m = mean_of({u, v, 40, 40});
      darkest = std::min(darkest, (m[0] + m[1] + m[2]) / 3);
      brightest = std::max(brightest, (m[0] + m[1] + m[2]) / 3);
    }
  std::printf("[ figures ] simulated room: 40x40 blocks from %.0f to %.0f grey levels\n", darkest, brightest);
  EXPECT_LT(darkest, 0.6 * brightest);
  EXPECT_LT(rig_->view(Side::left).vignette({0, 0}), 0.6F);
  EXPECT_FLOAT_EQ(rig_->view(Side::left).vignette({159.5, 119.5}), 1.0F);
  double lo = 0.0, hi = 0.0;
  cv::minMaxLoc(grey.reshape(1), &lo, &hi);
  EXPECT_GT(hi - lo, 100.0);  // contrast, not a flat grey card
}

TEST_F(BallVisionSimCamera, TheBallIsDrawnWhereTheCalibrationProjectsIt) {
  BallDetector detector(rig_->geometry().image_size());
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> x(0.0, 4.6), y(-0.4, 0.4), z(1.0, 1.9);
  double worst = 0.0;
  for (int k = 0; k < 40; ++k) {
    const Eigen::Vector3d p(x(rng), y(rng), z(rng));
    for (const Side side : {Side::left, Side::right}) {
      const auto d = detector.detect(rig_->render(side, 0s, still(p), static_cast<std::uint64_t>(k)));
      ASSERT_TRUE(d.found()) << p.transpose();
      worst = std::max(worst, cv::norm(d.best().centre_px - *rig_->geometry().project(side, p)));
    }
  }
  std::printf("[ figures ] still ball found within %.3f px of its projection\n", worst);
  EXPECT_LT(worst, 0.3);
}

TEST_F(BallVisionSimCamera, MotionBlurStretchesTheBallAlongItsImageVelocity) {
  BallDetector detector(rig_->geometry().image_size());
  // Across the view at 10 m/s, 1.8 m from the cameras: 12 px in an 8 ms exposure.
  const Eigen::Vector3d p0(0.6, 0.0, 1.5), v(0.0, -10.0, 0.0);
  const BallPath moving = [&](std::chrono::nanoseconds t) {
    return std::optional<Eigen::Vector3d>(p0 + v * std::chrono::duration<double>(t - 1s).count());
  };
  // The mask's extent near the ball (the room has other magenta things).
  const cv::Point2d at = *rig_->geometry().project(Side::left, p0);
  const cv::Rect near_ball(static_cast<int>(at.x) - 30, static_cast<int>(at.y) - 30, 60, 60);
  const auto spread = [&] {  // of the last detection's mask near the ball, along x and y [px]
    const cv::Moments m = cv::moments(detector.mask()(near_ball), true);
    return cv::Point2d(std::sqrt(m.mu20 / m.m00), std::sqrt(m.mu02 / m.m00));
  };
  const auto still_ball = detector.detect(rig_->render(Side::left, 1s, still(p0), 0));
  const cv::Point2d still_spread = spread();
  const auto blurred = detector.detect(rig_->render(Side::left, 1s, moving, 0));
  const cv::Point2d blurred_spread = spread();
  ASSERT_TRUE(still_ball.found() && blurred.found());
  EXPECT_LT(still_ball.best().elongation, 1.1);
  EXPECT_GT(blurred.best().elongation, 1.4);
  // Symmetric exposure: the blur's centre is where the ball is mid-exposure.
  EXPECT_LT(cv::norm(blurred.best().centre_px - still_ball.best().centre_px), 0.3);
  // Stretched sideways (along the image x axis), not up and down.
  EXPECT_GT(blurred_spread.x, 1.2 * still_spread.x);
  EXPECT_LT(blurred_spread.y, 1.1 * still_spread.y);
}

// The placement claim of sim_stereo.yml: both cameras see every throw into
// the catching window, whole, from the launcher until it passes the arm or
// lands on the arm's table.
TEST_F(BallVisionSimCamera, BothCamerasSeeTheWholeFlightIntoTheCatchingWindow) {
  const StereoGeometry& g = rig_->geometry();
  std::mt19937_64 rng(6);
  double closest_to_edge_px = 1e9, highest_m = 0.0;
  for (int k = 0; k < 500; ++k) {
    const auto t = vision_test::random_throw(rng, 0s);
    for (auto time = 0ns;; time += 5ms) {
      const auto p = t.at(time);
      ASSERT_TRUE(p.has_value());
      if (p->x() < 0.0 || p->z() < vision_test::table_top_m + t.radius_m) break;
      highest_m = std::max(highest_m, p->z());
      for (const Side side : {Side::left, Side::right}) {
        const auto px = g.project(side, *p);
        ASSERT_TRUE(px.has_value());
        const double radius_px =
            g.camera(side).camera_matrix(0, 0) * t.radius_m / (g.camera(side).camera_T_room * *p).z();
        const double edge = std::min({px->x, px->y, 319.0 - px->x, 239.0 - px->y}) - radius_px;
        closest_to_edge_px = std::min(closest_to_edge_px, edge);
      }
    }
  }
  std::printf(
      "[ figures ] 500 throws into the catching window, apex up to %.2f m: ball edge at least %.1f px inside "
      "both images until it passes the arm\n",
      highest_m, closest_to_edge_px);
  EXPECT_GT(closest_to_edge_px, 8.0);
}

}  // namespace
}  // namespace leadtime::vision
