#include "robot_agent/vision/ball_detector.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <random>

namespace leadtime::vision {
namespace {

const cv::Size size{320, 240};
const cv::Vec3f magenta{216, 41, 230};  // BGR of 0xe629d8

// A grey room with a left-to-right lighting gradient and sensor noise.
cv::Mat room(std::uint64_t seed, double noise = 2.5) {
  cv::Mat f(size, CV_32FC3);
  for (int v = 0; v < size.height; ++v)
    for (int u = 0; u < size.width; ++u) {
      const float light = 0.6F + 0.4F * static_cast<float>(u) / static_cast<float>(size.width);
      f.at<cv::Vec3f>(v, u) = cv::Vec3f(150, 160, 170) * light;
    }
  cv::Mat n(size, CV_32FC3);
  cv::RNG(seed).fill(n, cv::RNG::NORMAL, 0.0, noise);
  f += n;
  cv::Mat out;
  f.convertTo(out, CV_8UC3);
  return out;
}

// A disc with an anti-aliased edge (8×8 samples per pixel), drawn over `img`.
void paint_disc(cv::Mat& img, cv::Point2d c, double r, const cv::Vec3f& bgr) {
  constexpr int ss = 8;
  for (int v = std::max(0, int(c.y - r) - 2); v <= std::min(img.rows - 1, int(c.y + r) + 2); ++v)
    for (int u = std::max(0, int(c.x - r) - 2); u <= std::min(img.cols - 1, int(c.x + r) + 2); ++u) {
      int in = 0;
      for (int j = 0; j < ss; ++j)
        for (int i = 0; i < ss; ++i) {
          const double dx = u + (i + 0.5) / ss - 0.5 - c.x, dy = v + (j + 0.5) / ss - 0.5 - c.y;
          in += dx * dx + dy * dy <= r * r;
        }
      const float a = static_cast<float>(in) / (ss * ss);
      cv::Vec3b& p = img.at<cv::Vec3b>(v, u);
      for (int k = 0; k < 3; ++k) p[k] = cv::saturate_cast<uchar>(p[k] * (1 - a) + bgr[k] * a);
    }
}

TEST(BallVisionDetector, FindsTheBallToAFractionOfAPixelFromFarToNear) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(20.0, 300.0), v(20.0, 220.0), radius(1.6, 10.0), light(0.55, 1.0);
  BallDetector detector(size);
  double worst_px = 0.0, sum2 = 0.0;
  int found = 0;
  constexpr int cases = 300;
  for (int k = 0; k < cases; ++k) {
    cv::Mat img = room(static_cast<std::uint64_t>(k));
    const cv::Point2d c(u(rng), v(rng));
    const double r = radius(rng);
    paint_disc(img, c, r, magenta * static_cast<float>(light(rng)));
    const DetectionResult d = detector.detect(img);
    ASSERT_TRUE(d.found()) << "disc at " << c << " radius " << r;
    ++found;
    EXPECT_EQ(d.count, 1u);
    const double e = cv::norm(d.best().centre_px - c);
    worst_px = std::max(worst_px, e);
    sum2 += e * e;
    EXPECT_NEAR(d.best().area_px, std::numbers::pi * r * r, 0.35 * std::numbers::pi * r * r + 4.0);
  }
  const double rms_px = std::sqrt(sum2 / found);
  std::printf("[ figures ] ball centroid on %d discs of 1.6-10 px radius: rms %.3f px, worst %.3f px\n", found, rms_px,
              worst_px);
  EXPECT_LT(rms_px, 0.06);
  EXPECT_LT(worst_px, 0.2);
}

TEST(BallVisionDetector, AnEmptyRoomIsNoBlob) {
  BallDetector detector(size);
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    const DetectionResult d = detector.detect(room(seed, 6.0));
    EXPECT_EQ(d.verdict, Detection::no_blob);
    EXPECT_EQ(d.count, 0u);
  }
}

TEST(BallVisionDetector, MagentaThatIsNotBallShapedIsImplausible) {
  BallDetector detector(size);
  cv::Mat strip = room(1);
  cv::rectangle(strip, cv::Rect(100, 100, 40, 5), cv::Scalar(magenta), cv::FILLED);  // a folder's edge
  EXPECT_EQ(detector.detect(strip).verdict, Detection::implausible_blob);

  cv::Mat wall = room(2);
  cv::rectangle(wall, cv::Rect(40, 30, 200, 150), cv::Scalar(magenta), cv::FILLED);  // larger than a ball gets
  EXPECT_EQ(detector.detect(wall).verdict, Detection::implausible_blob);

  cv::Mat ring = room(3);
  cv::circle(ring, {160, 120}, 20, cv::Scalar(magenta), 3);  // a hoop
  EXPECT_EQ(detector.detect(ring).verdict, Detection::implausible_blob);

  cv::Mat cut = room(4);
  paint_disc(cut, {2.0, 120.0}, 6.0, magenta);  // cut by the border: its centre would be wrong
  EXPECT_EQ(detector.detect(cut).verdict, Detection::implausible_blob);
}

TEST(BallVisionDetector, PaleOrRedThingsAreNotTheBall) {
  BallDetector detector(size);
  cv::Mat pink = room(5);
  paint_disc(pink, {120, 100}, 8, {200, 165, 232});  // the ball's hue, too pale
  EXPECT_EQ(detector.detect(pink).verdict, Detection::no_blob);
  cv::Mat red = room(6);
  paint_disc(red, {120, 100}, 8, {40, 40, 205});
  EXPECT_EQ(detector.detect(red).verdict, Detection::no_blob);
  cv::Mat dark = room(7);
  paint_disc(dark, {120, 100}, 8, magenta * 0.12F);  // in deep shadow: too dark to tell its colour
  EXPECT_EQ(detector.detect(dark).verdict, Detection::no_blob);
}

TEST(BallVisionDetector, AHueBandThroughRedWrapsAroundZero) {
  BallColour red_band;  // a red ball: hues 170–179 and 0–10
  red_band.hue_min = 170;
  red_band.hue_max = 10;
  BallDetector detector(size, red_band);
  for (const cv::Vec3f& bgr : {cv::Vec3f{40, 40, 205}, cv::Vec3f{70, 30, 210}, cv::Vec3f{30, 70, 210}}) {
    cv::Mat img = room(8);
    paint_disc(img, {200.3, 80.6}, 5.0, bgr);
    const DetectionResult d = detector.detect(img);
    ASSERT_TRUE(d.found()) << bgr;
    EXPECT_LT(cv::norm(d.best().centre_px - cv::Point2d(200.3, 80.6)), 0.1);
  }
  cv::Mat img = room(9);
  paint_disc(img, {200, 80}, 5.0, magenta);  // magenta is outside a red band
  EXPECT_FALSE(detector.detect(img).found());
}

TEST(BallVisionDetector, SeveralBallsComeLargestFirst) {
  BallDetector detector(size);
  cv::Mat img = room(10);
  paint_disc(img, {60, 60}, 3.0, magenta);
  paint_disc(img, {250, 180}, 7.0, magenta);
  paint_disc(img, {150, 100}, 5.0, magenta);
  const DetectionResult d = detector.detect(img);
  ASSERT_EQ(d.count, 3u);
  EXPECT_LT(cv::norm(d.candidates[0].centre_px - cv::Point2d(250, 180)), 0.1);
  EXPECT_LT(cv::norm(d.candidates[1].centre_px - cv::Point2d(150, 100)), 0.1);
  EXPECT_LT(cv::norm(d.candidates[2].centre_px - cv::Point2d(60, 60)), 0.1);
}

TEST(BallVisionDetector, BadFramesAreReportedNotFatal) {
  BallDetector detector(size);
  EXPECT_EQ(detector.detect(cv::Mat()).verdict, Detection::bad_frame);
  EXPECT_EQ(detector.detect(cv::Mat(480, 640, CV_8UC3, cv::Scalar::all(0))).verdict, Detection::bad_frame);
  EXPECT_EQ(detector.detect(cv::Mat(size, CV_8UC1, cv::Scalar::all(0))).verdict, Detection::bad_frame);
  EXPECT_EQ(detector.detect(cv::Mat(size, CV_32FC3, cv::Scalar::all(0))).verdict, Detection::bad_frame);
}

// Seeded frames of coloured junk: whatever the detector says, it says it
// with finite numbers and within the image.
TEST(BallVisionDetector, RandomFramesNeverGiveNaNOrPointsOutsideTheImage) {
  BallDetector detector(size);
  cv::RNG rng(7);
  int found = 0;
  for (int k = 0; k < 200; ++k) {
    cv::Mat img(size, CV_8UC3);
    rng.fill(img, cv::RNG::UNIFORM, 0, 256);
    if (k % 2 == 1) cv::GaussianBlur(img, img, {0, 0}, 1.0 + k % 5);  // blotches of every size
    const DetectionResult d = detector.detect(img);
    ASSERT_NE(d.verdict, Detection::bad_frame);
    found += d.found();
    for (std::size_t i = 0; i < d.count; ++i) {
      const cv::Point2d c = d.candidates[i].centre_px;
      ASSERT_TRUE(std::isfinite(c.x) && std::isfinite(c.y));
      EXPECT_TRUE(c.x >= 0 && c.x < size.width && c.y >= 0 && c.y < size.height);
    }
  }
  std::printf("[ figures ] random frames with a ball-like blob: %d of 200\n", found);
}

}  // namespace
}  // namespace leadtime::vision
