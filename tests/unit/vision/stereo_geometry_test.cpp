#include "robot_agent/vision/stereo_geometry.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <opencv2/calib3d.hpp>
#include <random>

#include "tests/support/sim_throws.hpp"

namespace leadtime::vision {
namespace {

// Points where balls fly: from the launcher to just past the arm.
Eigen::Vector3d flight_volume_point(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> x(0.0, 4.7), y(-0.5, 0.5), z(0.9, 2.0);
  return {x(rng), y(rng), z(rng)};
}

TEST(StereoGeometry, TriangulatesProjectedPointsBackExactly) {
  const StereoGeometry g(vision_test::sim_calibration());
  std::mt19937_64 rng(1);
  double worst_m = 0.0, worst_epipolar_px = 0.0;
  for (int k = 0; k < 2000; ++k) {
    const Eigen::Vector3d p = flight_volume_point(rng);
    const auto l = g.project(Side::left, p);
    const auto r = g.project(Side::right, p);
    ASSERT_TRUE(l && r);
    const StereoPoint s = g.triangulate(*l, *r);
    ASSERT_TRUE(s.ok()) << static_cast<int>(s.verdict) << " at " << p.transpose();
    worst_m = std::max(worst_m, (s.room_p_m - p).norm());
    worst_epipolar_px = std::max(worst_epipolar_px, s.epipolar_px);
    EXPECT_LT(s.reprojection_px, 1e-6);
  }
  EXPECT_LT(worst_m, 1e-6);
  EXPECT_LT(worst_epipolar_px, 1e-6);
}

// Independent reference: OpenCV's own DLT (cv::triangulatePoints) on the
// undistorted normalised points with projections [I|0] and [R|T].
TEST(StereoGeometry, AgreesWithOpenCvTriangulatePointsOnNoisyPoints) {
  const StereoCalibration c = vision_test::sim_calibration();
  const StereoGeometry g(c);
  const cv::Matx34d p_left(1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0);
  cv::Matx34d p_right;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) p_right(i, j) = c.right_R_left(i, j);
    p_right(i, 3) = c.right_t_left_m[i];
  }
  std::mt19937_64 rng(2);
  std::normal_distribution<double> noise(0.0, 0.2);  // [px]
  double worst_m = 0.0;
  for (int k = 0; k < 500; ++k) {
    const Eigen::Vector3d p = flight_volume_point(rng);
    cv::Point2d l = *g.project(Side::left, p), r = *g.project(Side::right, p);
    l += cv::Point2d(noise(rng), noise(rng));
    r += cv::Point2d(noise(rng), noise(rng));
    const StereoPoint ours = g.triangulate(l, r, {.max_epipolar_px = 10, .max_reprojection_px = 10});
    ASSERT_TRUE(ours.ok());

    std::vector<cv::Point2d> ln, rn;
    cv::undistortPoints(std::vector<cv::Point2d>{l}, ln, c.left.camera_matrix, c.left.distortion);
    cv::undistortPoints(std::vector<cv::Point2d>{r}, rn, c.right.camera_matrix, c.right.distortion);
    cv::Mat h;
    cv::triangulatePoints(p_left, p_right, ln, rn, h);
    h.convertTo(h, CV_64F);
    const Eigen::Vector3d left_p(h.at<double>(0) / h.at<double>(3), h.at<double>(1) / h.at<double>(3),
                                 h.at<double>(2) / h.at<double>(3));
    const Eigen::Vector3d theirs = c.left.room_T_camera * left_p;
    // Both are linear two-view estimates minimising slightly different
    // errors: they agree to a small fraction of the error noise causes.
    worst_m = std::max(worst_m, (ours.room_p_m - theirs).norm() / std::max(1e-9, (ours.room_p_m - p).norm()));
  }
  std::printf("[ figures ] our triangulation against cv::triangulatePoints, 0.2 px noise: worst %.1f %% of the error\n",
              100.0 * worst_m);
  EXPECT_LT(worst_m, 0.1);
}

TEST(StereoGeometry, RejectsPairsOffTheEpipolarLine) {
  const StereoGeometry g(vision_test::sim_calibration());
  const Eigen::Vector3d p(2.0, 0.1, 1.6);
  const cv::Point2d l = *g.project(Side::left, p), r = *g.project(Side::right, p);
  EXPECT_TRUE(g.triangulate(l, r + cv::Point2d(0, 1.5)).ok());
  const StereoPoint off = g.triangulate(l, r + cv::Point2d(0, 4.0));
  EXPECT_EQ(off.verdict, PairVerdict::epipolar_mismatch);
  EXPECT_NEAR(off.epipolar_px, 4.0, 0.3);
  // Allowed on the rows but checked by reprojection: 5 px apart reproject 2.5 px off each.
  const StereoPoint loose =
      g.triangulate(l, r + cv::Point2d(0, 5.0), {.max_epipolar_px = 10, .max_reprojection_px = 2});
  EXPECT_EQ(loose.verdict, PairVerdict::reprojection_error);
}

TEST(StereoGeometry, RejectsPointsBehindTheCamerasOrBeyondRange) {
  const StereoGeometry g(vision_test::sim_calibration());
  const Eigen::Vector3d p(3.0, 0.0, 1.5);
  const cv::Point2d l = *g.project(Side::left, p), r = *g.project(Side::right, p);
  // The right image's point as far right of the left image's as it should
  // be left of it, on the same row: negative disparity, behind the rig.
  EXPECT_EQ(g.triangulate(l, {2.0 * l.x - r.x, r.y}).verdict, PairVerdict::out_of_range);
  // Almost no disparity: ~1 km away.
  const Eigen::Vector3d far(1000.0, 0.0, 100.0);
  EXPECT_EQ(g.triangulate(*g.project(Side::left, far), *g.project(Side::right, far)).verdict,
            PairVerdict::out_of_range);
  EXPECT_FALSE(g.project(Side::left, Eigen::Vector3d(-3.0, 0.0, 1.5)).has_value());  // behind the rig
}

TEST(StereoGeometry, NonFinitePointsAreRefusedNotPropagated) {
  const StereoGeometry g(vision_test::sim_calibration());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const StereoPoint s = g.triangulate({nan, 100}, {120, 100});
  EXPECT_EQ(s.verdict, PairVerdict::not_finite);
  EXPECT_TRUE(s.room_p_m.allFinite());
  EXPECT_EQ(g.triangulate({std::numeric_limits<double>::infinity(), 1}, {1, 1}).verdict, PairVerdict::not_finite);
}

}  // namespace
}  // namespace leadtime::vision
