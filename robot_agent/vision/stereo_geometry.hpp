#pragma once

// The calibrated pair as geometry: projecting a room point into either image
// (with lens distortion) and triangulating a pair of image points back into
// the room. Rectification (cv::stereoRectify) is computed once here; per pair
// the two points are undistorted into the rectified pair (cv::undistortPoints),
// must lie on the same row there (the epipolar check), and are triangulated
// in closed form (the DLT of a rectified pair), then checked by reprojecting
// into the original images.

#include <Eigen/Geometry>
#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>

#include "robot_agent/vision/stereo_calibration.hpp"

namespace leadtime::vision {

enum class Side : std::uint8_t { left, right };

struct CameraModel {
  cv::Matx33d camera_matrix;
  cv::Mat distortion;  // 1×N CV_64F
  Eigen::Isometry3d room_T_camera;
  Eigen::Isometry3d camera_T_room;

  // Where a point in this camera's frame appears [px]; nothing behind the
  // camera (z ≤ 1 cm).
  [[nodiscard]] std::optional<cv::Point2d> project(const Eigen::Vector3d& camera_p_m) const noexcept;
};

struct TriangulationLimits {
  double max_epipolar_px = 2.0;      // rows of the two points after rectification
  double max_reprojection_px = 2.0;  // in each original image
  double min_range_m = 0.2;          // from the left camera
  double max_range_m = 15.0;
};

enum class PairVerdict : std::uint8_t {
  ok,
  epipolar_mismatch,   // rows disagree: not the same thing in both images
  out_of_range,        // behind the cameras, too near or too far (disparity)
  reprojection_error,  // the point does not reproject onto the measured ones
  not_finite,
};

struct StereoPoint {
  PairVerdict verdict = PairVerdict::not_finite;
  Eigen::Vector3d room_p_m = Eigen::Vector3d::Zero();  // meaningful when ok
  double epipolar_px = 0.0;
  double disparity_px = 0.0;
  double reprojection_px = 0.0;  // the worse image's

  [[nodiscard]] bool ok() const noexcept { return verdict == PairVerdict::ok; }
};

class StereoGeometry {
 public:
  explicit StereoGeometry(const StereoCalibration& calibration);

  [[nodiscard]] const CameraModel& camera(Side side) const noexcept { return side == Side::left ? left_ : right_; }
  [[nodiscard]] cv::Size image_size() const noexcept { return image_size_; }
  [[nodiscard]] double baseline_m() const noexcept { return baseline_m_; }
  // The rectified pair's focal length [px].
  [[nodiscard]] double rectified_focal_px() const noexcept { return p1_(0, 0); }

  // Where a room point appears in one image [px]; nothing behind that camera.
  [[nodiscard]] std::optional<cv::Point2d> project(Side side, const Eigen::Vector3d& room_p_m) const noexcept;

  // An image point in the rectified pair [px].
  [[nodiscard]] cv::Point2d rectify(Side side, cv::Point2d image_px) const noexcept;

  [[nodiscard]] StereoPoint triangulate(cv::Point2d left_px, cv::Point2d right_px,
                                        const TriangulationLimits& limits = {}) const noexcept;

  // The covariance [m²] of a point triangulated at `room_p_m` from image
  // points each measured to `pixel_sigma` [px]: at depth Z across the line
  // of sight Z·σ/f, along it Z²·√2·σ/(f·B) (the disparity's error), turned
  // from the left camera into the room frame. For the ball filter.
  [[nodiscard]] Eigen::Matrix3d point_covariance(const Eigen::Vector3d& room_p_m, double pixel_sigma) const noexcept;

 private:
  CameraModel left_;
  CameraModel right_;
  cv::Size image_size_;
  double baseline_m_ = 0.0;
  Eigen::Isometry3d right_T_left_;
  cv::Matx33d r1_, r2_;  // camera → rectified camera
  cv::Matx34d p1_, p2_;  // rectified projections
};

}  // namespace leadtime::vision
