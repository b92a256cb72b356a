#include "robot_agent/vision/stereo_geometry.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

namespace leadtime::vision {
namespace {

CameraModel model_of(const CameraCalibration& c) {
  CameraModel m;
  m.camera_matrix = c.camera_matrix;
  m.distortion = cv::Mat(c.distortion, true).reshape(1, 1);
  m.room_T_camera = c.room_T_camera;
  m.camera_T_room = c.room_T_camera.inverse();
  return m;
}

}  // namespace

std::optional<cv::Point2d> CameraModel::project(const Eigen::Vector3d& camera_p_m) const noexcept {
  if (!(camera_p_m.z() > 0.01) || !camera_p_m.allFinite()) return std::nullopt;
  // Headers over stack memory: projectPoints writes into `out` without allocating it.
  cv::Vec3d object(camera_p_m.x(), camera_p_m.y(), camera_p_m.z());
  cv::Point2d out;
  cv::Mat object_mat(1, 1, CV_64FC3, &object);
  cv::Mat out_mat(1, 1, CV_64FC2, &out);
  const cv::Vec3d zero(0.0, 0.0, 0.0);
  cv::projectPoints(object_mat, zero, zero, camera_matrix, distortion, out_mat);
  if (!std::isfinite(out.x) || !std::isfinite(out.y)) return std::nullopt;
  return out;
}

StereoGeometry::StereoGeometry(const StereoCalibration& c)
    : left_(model_of(c.left)), right_(model_of(c.right)), image_size_(c.image_size), baseline_m_(c.baseline_m()) {
  Eigen::Matrix3d r;
  cv::cv2eigen(cv::Mat(c.right_R_left), r);
  right_T_left_ = Eigen::Isometry3d::Identity();
  right_T_left_.linear() = r;
  right_T_left_.translation() = Eigen::Vector3d(c.right_t_left_m[0], c.right_t_left_m[1], c.right_t_left_m[2]);
  cv::Mat r1, r2, p1, p2, q;
  cv::stereoRectify(left_.camera_matrix, left_.distortion, right_.camera_matrix, right_.distortion, image_size_,
                    c.right_R_left, c.right_t_left_m, r1, r2, p1, p2, q, cv::CALIB_ZERO_DISPARITY, 0.0);
  r1_ = cv::Matx33d(r1);
  r2_ = cv::Matx33d(r2);
  p1_ = cv::Matx34d(p1);
  p2_ = cv::Matx34d(p2);
}

std::optional<cv::Point2d> StereoGeometry::project(Side side, const Eigen::Vector3d& room_p_m) const noexcept {
  const CameraModel& cam = camera(side);
  return cam.project(cam.camera_T_room * room_p_m);
}

cv::Point2d StereoGeometry::rectify(Side side, cv::Point2d image_px) const noexcept {
  const CameraModel& cam = camera(side);
  cv::Point2d out;
  cv::Mat in_mat(1, 1, CV_64FC2, &image_px);
  cv::Mat out_mat(1, 1, CV_64FC2, &out);
  // More iterations than OpenCV's default five: exact to 1e-6 px in the corners too.
  cv::undistortPoints(in_mat, out_mat, cam.camera_matrix, cam.distortion, side == Side::left ? r1_ : r2_,
                      side == Side::left ? p1_ : p2_,
                      cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 30, 1e-10));
  return out;
}

StereoPoint StereoGeometry::triangulate(cv::Point2d left_px, cv::Point2d right_px,
                                        const TriangulationLimits& limits) const noexcept {
  StereoPoint s;
  if (!std::isfinite(left_px.x) || !std::isfinite(left_px.y) || !std::isfinite(right_px.x) ||
      !std::isfinite(right_px.y)) {
    return s;
  }
  const cv::Point2d l = rectify(Side::left, left_px);
  const cv::Point2d r = rectify(Side::right, right_px);
  s.epipolar_px = std::abs(l.y - r.y);
  // Rectified: x_l = f·X/Z + cx1, x_r = (f·X + Tx)/Z + cx2, so Z = −Tx/(disparity).
  s.disparity_px = (l.x - p1_(0, 2)) - (r.x - p2_(0, 2));
  if (!std::isfinite(s.epipolar_px) || !std::isfinite(s.disparity_px)) return s;
  if (s.epipolar_px > limits.max_epipolar_px) {
    s.verdict = PairVerdict::epipolar_mismatch;
    return s;
  }
  const double z = -p2_(0, 3) / s.disparity_px;
  if (!(s.disparity_px > 0.0) || z < limits.min_range_m || z > limits.max_range_m) {
    s.verdict = PairVerdict::out_of_range;
    return s;
  }
  const double row = 0.5 * (l.y + r.y);
  const Eigen::Vector3d rect_p((l.x - p1_(0, 2)) * z / p1_(0, 0), (row - p1_(1, 2)) * z / p1_(1, 1), z);
  Eigen::Matrix3d r1;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r1(i, j) = r1_(i, j);
  const Eigen::Vector3d left_p = r1.transpose() * rect_p;

  const auto left_back = left_.project(left_p);
  const auto right_back = right_.project(right_T_left_ * left_p);
  if (!left_back || !right_back) {
    s.verdict = PairVerdict::out_of_range;
    return s;
  }
  s.reprojection_px = std::max(cv::norm(*left_back - left_px), cv::norm(*right_back - right_px));
  s.room_p_m = left_.room_T_camera * left_p;
  if (!s.room_p_m.allFinite() || !std::isfinite(s.reprojection_px)) {
    s.verdict = PairVerdict::not_finite;
    return s;
  }
  s.verdict = s.reprojection_px > limits.max_reprojection_px ? PairVerdict::reprojection_error : PairVerdict::ok;
  return s;
}

Eigen::Matrix3d StereoGeometry::point_covariance(const Eigen::Vector3d& room_p_m, double pixel_sigma) const noexcept {
  const double z = std::max(0.2, (left_.camera_T_room * room_p_m).z());
  const double f = rectified_focal_px();
  const double across = z * pixel_sigma / f;
  const double along = z * z * std::sqrt(2.0) * pixel_sigma / (f * baseline_m_);
  const Eigen::Vector3d sigma2(across * across, across * across, along * along);
  const Eigen::Matrix3d r = left_.room_T_camera.linear();
  return r * sigma2.asDiagonal() * r.transpose();
}

}  // namespace leadtime::vision
