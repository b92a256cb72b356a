#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <random>

#include "robot_agent/vision/sim_stereo_rig.hpp"
#include "robot_agent/vision/stereo_ball_tracker.hpp"
#include "shared/core/error.hpp"
#include "tests/support/centroid_error.hpp"
#include "tests/support/sim_throws.hpp"

namespace leadtime::vision {
namespace {

using namespace std::chrono_literals;

class BallVisionRealCamera : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    ideal_ = new SimStereoRig(vision_test::sim_calibration(), vision_test::catching_scene(), ideal_camera());
    real_ = new SimStereoRig(vision_test::sim_calibration(), vision_test::catching_scene(), realistic_camera());
  }
  static void TearDownTestSuite() {
    delete ideal_;
    delete real_;
    ideal_ = real_ = nullptr;
  }
  static SimStereoRig* ideal_;
  static SimStereoRig* real_;
};
SimStereoRig* BallVisionRealCamera::ideal_ = nullptr;
SimStereoRig* BallVisionRealCamera::real_ = nullptr;

// FNV-1a over every byte of a stereo pair, on from `h`.
void hash_pair(std::uint64_t& h, const StereoFrame& f) {
  for (const cv::Mat* m : {&f.left, &f.right}) {
    for (std::size_t i = 0; i < m->total() * 3; ++i) {
      h ^= m->data[i];
      h *= 1099511628211ULL;
    }
  }
}

// FNV-1a over every byte of a few frames of a throw.
std::uint64_t frames_hash(const SimStereoRig& rig) {
  std::uint64_t h = 1469598103934665603ULL;
  const auto t = vision_test::BallisticThrow::into({0.4, 0.1, 1.3}, 0.8, 1s);
  for (int k = 0; k < 6; ++k) {
    hash_pair(
        h, rig.render_pair(
               1s + 140ms * k, [&](std::chrono::nanoseconds at) { return t.at(at); }, static_cast<std::uint64_t>(k)));
  }
  return h;
}

TEST_F(BallVisionRealCamera, TheIdealCameraRendersExactlyAsTheFlatDiscRendererDid) {
  // These frames' hash as the renderer drew them before it had a realistic
  // camera (a flat anti-aliased disc, Gaussian noise per channel): the
  // idealised site sees the very same images.
  EXPECT_EQ(frames_hash(*ideal_), 0x485eb73409fe480fULL);
  EXPECT_NE(frames_hash(*real_), 0x485eb73409fe480fULL);
  const SimCameraParams ideal = ideal_camera();
  EXPECT_FALSE(ideal.shaded_ball || ideal.bayer);
  EXPECT_EQ(ideal.lens_blur_sigma_px, 0.0);
  EXPECT_EQ(ideal.electrons_per_level, 0.0);
}

// The realistic camera's frames are pinned too, with and without a ball: a
// change to the renderer that is meant to leave them alone (a faster way to
// the same bytes) must leave every byte as it was; one that means to change
// them changes this hash, and the figures measured with the old frames.
// The bytes go through OpenCV's blur, noise and demosaicing: another OpenCV
// (Debian 12 has 4.6) or CPU code path may change them with no fault here.
TEST_F(BallVisionRealCamera, TheRealisticCameraRendersThePinnedFrames) {
  std::uint64_t h = frames_hash(*real_);
  // And frames without a ball.
  for (std::uint64_t k = 10; k < 12; ++k) hash_pair(h, real_->render_pair(2s, {}, k));
  EXPECT_EQ(h, 0xbda473da52c221ccULL) << std::hex << h;
}

// The thesis's rig (§4.0.1): 320×240 images, a 35 mm ball; its range from the
// cameras runs from 6 m at the launcher to 1.5 m at the arm.
TEST_F(BallVisionRealCamera, CentroidErrorAtTheThesisSizesIsARealCamerasNotAPerfectDiscs) {
  for (const double range_m : {5.0, 3.0, 1.5}) {
    const auto ideal = vision_test::measure_centroid_errors(*ideal_, range_m, 100, 41);
    const auto real = vision_test::measure_centroid_errors(*real_, range_m, 100, 41);
    std::printf(
        "[ figures ] ball %.1f m away (radius %.2f px): centroid error ideal median %.3f p95 %.3f px, "
        "realistic median %.3f p95 %.3f px (found %d/%d, %d/%d)\n",
        range_m, real.radius_px, ideal.median(), ideal.p95(), real.median(), real.p95(), ideal.found, ideal.images,
        real.found, real.images);
    // Today's flat disc: a few hundredths of a pixel.
    EXPECT_LT(ideal.median(), 0.06) << range_m;
    EXPECT_LT(ideal.p95(), 0.12) << range_m;
    // A real camera's image of the ball: a tenth of a pixel and more, yet the detector still finds it.
    EXPECT_GT(real.median(), 0.08) << range_m;
    EXPECT_GT(real.p95(), 0.2) << range_m;
    EXPECT_LT(real.median(), 0.5) << range_m;
    EXPECT_GE(real.found_rate(), 0.98) << range_m;
  }
}

TEST_F(BallVisionRealCamera, TheLitBallIsBrighterOnTopThanBelow) {
  // 1.5 m in front of the left camera: a 6 px radius ball under the ceiling's lights.
  const CameraModel& cam = real_->geometry().camera(Side::left);
  const Eigen::Vector3d p = cam.room_T_camera * Eigen::Vector3d(0.0, 0.0, 1.5);
  const auto still = [p](std::chrono::nanoseconds) { return std::optional<Eigen::Vector3d>(p); };
  SimCameraParams shaded = ideal_camera();
  shaded.shaded_ball = true;
  shaded.ball_specular = realistic_camera().ball_specular;
  shaded.noise_sigma = 0.0;
  SimCameraParams flat = ideal_camera();
  flat.noise_sigma = 0.0;
  const cv::Point2d at = *real_->geometry().project(Side::left, p);
  const auto top_over_bottom = [&](const SimCameraParams& params) {
    const SimStereoRig rig(vision_test::sim_calibration(), vision_test::catching_scene(), params);
    const cv::Mat image = rig.render(Side::left, 1s, still, 0);
    const auto red = [&](int dv) {  // the ball's red channel, 4 px above (−) or below (+) its centre
      return image.at<cv::Vec3b>(static_cast<int>(std::lround(at.y)) + dv, static_cast<int>(std::lround(at.x)))[2];
    };
    return static_cast<double>(red(-4)) / static_cast<double>(red(4));
  };
  const double shaded_ratio = top_over_bottom(shaded), flat_ratio = top_over_bottom(flat);
  std::printf("[ figures ] ball at 1.5 m: top / bottom red level %.2f shaded, %.2f flat\n", shaded_ratio, flat_ratio);
  EXPECT_GT(shaded_ratio, 1.2);
  EXPECT_NEAR(flat_ratio, 1.0, 0.05);
}

TEST_F(BallVisionRealCamera, TheSensorsNoiseGrowsWithTheLight) {
  // Frame-to-frame noise of the empty room, in its darker and brighter pixels:
  // shot noise makes the brighter ones noisier (the ideal camera's is flat).
  const auto noise_by_level = [](const SimStereoRig& rig) {
    const cv::Mat a = rig.render(Side::left, 0s, {}, 1), b = rig.render(Side::left, 0s, {}, 2);
    const cv::Mat& clean = rig.view(Side::left).background();
    double sum2[2] = {0, 0};
    int count[2] = {0, 0};
    for (int v = 2; v < a.rows - 2; ++v) {
      for (int u = 2; u < a.cols - 2; ++u) {
        const float level = clean.at<cv::Vec3f>(v, u)[1];
        if (level < 40.0F || level > 220.0F) continue;
        const int bin = level < 100.0F ? 0 : 1;
        const double d = static_cast<double>(a.at<cv::Vec3b>(v, u)[1]) - b.at<cv::Vec3b>(v, u)[1];
        sum2[bin] += d * d;
        ++count[bin];
      }
    }
    // The difference of two frames has twice one frame's variance.
    return std::pair(std::sqrt(sum2[0] / count[0] / 2.0), std::sqrt(sum2[1] / count[1] / 2.0));
  };
  const auto [ideal_dark, ideal_bright] = noise_by_level(*ideal_);
  const auto [real_dark, real_bright] = noise_by_level(*real_);
  std::printf("[ figures ] green noise, levels 40-100 / 100-220: ideal %.2f / %.2f, realistic %.2f / %.2f\n",
              ideal_dark, ideal_bright, real_dark, real_bright);
  EXPECT_NEAR(ideal_dark, ideal_bright, 0.15);
  EXPECT_GT(real_bright, 1.2 * real_dark);
  // √(level / 20 e⁻ per level) with 0.75 levels of read noise, before demosaicing: 1.5–3.3 levels.
  EXPECT_GT(real_dark, 1.0);
  EXPECT_LT(real_bright, 3.5);
}

TEST_F(BallVisionRealCamera, TheTrackerStillFollowsThrowsThroughARealCamera) {
  // 10 seeded throws into the catching window at 50 Hz, both cameras realistic.
  std::mt19937_64 rng(11);
  int pairs = 0, fixes = 0;
  double near2 = 0.0, far2 = 0.0;
  int near_n = 0, far_n = 0;
  std::uint64_t index = 0;
  for (int k = 0; k < 10; ++k) {
    StereoBallTracker tracker(vision_test::sim_calibration());
    const auto t = vision_test::random_throw(rng, 1s);
    for (auto time = 1s + 20ms; time < 2s; time += 20ms) {
      const auto truth = t.at(time);
      if (!truth || truth->x() < 0.0 || truth->z() < vision_test::table_top_m + 0.035) break;
      const StereoFrame f = real_->render_pair(time, t.path(), index++);
      const BallObservation seen = tracker.process(f.left, f.right, time);
      ++pairs;
      if (!seen.room_p_m) continue;
      ++fixes;
      const double e2 = (*seen.room_p_m - *truth).squaredNorm();
      // Within 3 m of the cameras' bar (x = −1.6) or beyond.
      if (truth->x() < 1.4) {
        near2 += e2;
        ++near_n;
      } else {
        far2 += e2;
        ++far_n;
      }
    }
  }
  const double near_rms = std::sqrt(near2 / near_n), far_rms = std::sqrt(far2 / far_n);
  std::printf(
      "[ figures ] realistic camera, 10 throws: %d of %d pairs fixed; triangulation RMS %.1f mm within 3 m, "
      "%.1f mm beyond\n",
      fixes, pairs, 1e3 * near_rms, 1e3 * far_rms);
  EXPECT_GE(fixes, 0.95 * pairs);
  EXPECT_LT(near_rms, 0.02);
  EXPECT_LT(far_rms, 0.1);
}

TEST(BallVisionRealCameraParams, InvalidParamsAreRefusedNamingTheField) {
  SimCameraParams p = realistic_camera();
  EXPECT_NO_THROW(validate(p));
  p.lens_blur_sigma_px = -0.1;
  try {
    validate(p);
    FAIL() << "a negative PSF was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("lens_blur_sigma_px"), std::string::npos) << e.what();
  }
  p = realistic_camera();
  p.electrons_per_level = std::nan("");
  EXPECT_THROW(validate(p), Error);
  p = realistic_camera();
  p.ball_specular = 2.0;
  EXPECT_THROW((SimStereoRig{vision_test::sim_calibration(), vision_test::catching_scene(), p}), Error);
}

}  // namespace
}  // namespace leadtime::vision
