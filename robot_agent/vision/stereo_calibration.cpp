#include "robot_agent/vision/stereo_calibration.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/core/eigen.hpp>
#include <sstream>
#include <system_error>

#include "shared/core/error.hpp"

namespace leadtime::vision {
namespace {

constexpr double rad_to_deg = 180.0 / std::numbers::pi;

std::string prefix(const std::string& source) {
  return (source.empty() ? std::string("calibration") : source) + ": ";
}

[[noreturn]] void fail(const std::string& source, const std::string& field, const std::string& reason) {
  throw Error(prefix(source) + "field '" + field + "' " + reason);
}

// fs["left"]["camera_matrix"] for "left.camera_matrix".
cv::FileNode node_at(const cv::FileStorage& fs, const std::string& field) {
  const auto dot = field.find('.');
  if (dot == std::string::npos) return fs[field];
  const cv::FileNode parent = fs[field.substr(0, dot)];
  if (!parent.isMap()) return cv::FileNode();
  return parent[field.substr(dot + 1)];
}

class Reader {
 public:
  Reader(const cv::FileStorage& fs, std::string source) : fs_(fs), source_(std::move(source)) {}

  int integer(const std::string& field) const {
    const cv::FileNode n = present(field);
    if (!n.isInt()) fail(source_, field, "must be an integer");
    return static_cast<int>(n);
  }

  // A rows×cols matrix of finite numbers; cols == 0 accepts a row or column
  // vector of any of `lengths`.
  cv::Mat matrix(const std::string& field, int rows, int cols, const std::vector<int>& lengths = {}) const {
    const cv::FileNode n = present(field);
    cv::Mat m;
    try {
      if (n.isMap()) n >> m;
    } catch (const cv::Exception&) {
      m.release();
    }
    const std::string shape = cols == 0 ? "a vector of " + joined(lengths) + " numbers"
                                        : "a " + std::to_string(rows) + "x" + std::to_string(cols) + " matrix";
    if (m.empty() || m.channels() != 1) fail(source_, field, "must be " + shape);
    if (cols == 0) {
      const int length = static_cast<int>(m.total());
      const bool vector_shape = m.rows == 1 || m.cols == 1;
      if (!vector_shape || std::find(lengths.begin(), lengths.end(), length) == lengths.end()) {
        fail(source_, field,
             "must be " + shape + " (has " + std::to_string(m.rows) + "x" + std::to_string(m.cols) + ")");
      }
    } else if (m.rows != rows || m.cols != cols) {
      fail(source_, field, "must be " + shape + " (has " + std::to_string(m.rows) + "x" + std::to_string(m.cols) + ")");
    }
    cv::Mat d;
    m.convertTo(d, CV_64F);
    if (!cv::checkRange(d)) fail(source_, field, "holds a non-finite number");
    return d;
  }

 private:
  cv::FileNode present(const std::string& field) const {
    const cv::FileNode n = node_at(fs_, field);
    if (n.empty() || n.isNone()) fail(source_, field, "is missing");
    return n;
  }

  static std::string joined(const std::vector<int>& v) {
    std::string s;
    for (std::size_t i = 0; i < v.size(); ++i)
      s += (i == 0 ? "" : i + 1 == v.size() ? " or " : ", ") + std::to_string(v[i]);
    return s;
  }

  const cv::FileStorage& fs_;
  std::string source_;
};

const std::vector<int> distortion_lengths{4, 5, 8, 12, 14};

CameraCalibration read_camera(const Reader& r, const std::string& side, const std::string& source) {
  CameraCalibration c;
  c.camera_matrix = cv::Matx33d(r.matrix(side + ".camera_matrix", 3, 3));
  const cv::Mat d = r.matrix(side + ".distortion_coefficients", 0, 0, distortion_lengths);
  c.distortion.assign(d.begin<double>(), d.end<double>());
  const cv::Mat t = r.matrix(side + ".room_T_camera", 4, 4);
  if (cv::norm(t.row(3) - cv::Mat(cv::Matx14d(0, 0, 0, 1))) > 1e-9) {
    fail(source, side + ".room_T_camera", "must be a rigid transform (last row 0 0 0 1)");
  }
  Eigen::Matrix4d m;
  cv::cv2eigen(t, m);
  c.room_T_camera.matrix() = m;
  return c;
}

double rotation_defect(const Eigen::Matrix3d& r) {
  return std::max((r.transpose() * r - Eigen::Matrix3d::Identity()).norm(), std::abs(r.determinant() - 1.0));
}

double angle_deg(const Eigen::Matrix3d& r) {
  return Eigen::AngleAxisd(r).angle() * rad_to_deg;
}

void check_camera(const CameraCalibration& c, const std::string& side, const StereoCalibration& s,
                  const StereoPairLimits& limits) {
  const cv::Matx33d& k = c.camera_matrix;
  const bool pinhole =
      k(0, 0) > 0.0 && k(1, 1) > 0.0 && k(1, 0) == 0.0 && k(2, 0) == 0.0 && k(2, 1) == 0.0 && k(2, 2) == 1.0;
  if (!pinhole) fail(s.source, side + ".camera_matrix", "must be [fx s cx; 0 fy cy; 0 0 1] with fx, fy > 0");
  const bool centred =
      k(0, 2) >= 0.0 && k(0, 2) <= s.image_size.width && k(1, 2) >= 0.0 && k(1, 2) <= s.image_size.height;
  if (!centred) fail(s.source, side + ".camera_matrix", "puts the principal point outside the image");
  if (std::find(distortion_lengths.begin(), distortion_lengths.end(), static_cast<int>(c.distortion.size())) ==
      distortion_lengths.end()) {
    fail(s.source, side + ".distortion_coefficients", "must hold 4, 5, 8, 12 or 14 numbers");
  }
  for (const double d : c.distortion) {
    if (!std::isfinite(d)) fail(s.source, side + ".distortion_coefficients", "holds a non-finite number");
  }
  if (!c.room_T_camera.matrix().allFinite()) fail(s.source, side + ".room_T_camera", "holds a non-finite number");
  if (rotation_defect(c.room_T_camera.linear()) > limits.rotation_tolerance) {
    fail(s.source, side + ".room_T_camera", "must hold a rotation (orthonormal, det +1) in its top-left 3x3");
  }
}

}  // namespace

void check_stereo_calibration(const StereoCalibration& s, cv::Size expected_size, const StereoPairLimits& limits) {
  if (s.image_size != expected_size) {
    std::ostringstream m;
    m << "declares " << s.image_size.width << "x" << s.image_size.height << " images, the cameras deliver "
      << expected_size.width << "x" << expected_size.height;
    fail(s.source, "image_width", m.str());
  }
  check_camera(s.left, "left", s, limits);
  check_camera(s.right, "right", s, limits);

  Eigen::Matrix3d r;
  cv::cv2eigen(cv::Mat(s.right_R_left), r);
  const Eigen::Vector3d t(s.right_t_left_m[0], s.right_t_left_m[1], s.right_t_left_m[2]);
  if (!r.allFinite()) fail(s.source, "R", "holds a non-finite number");
  if (!t.allFinite()) fail(s.source, "T", "holds a non-finite number");
  if (rotation_defect(r) > limits.rotation_tolerance) {
    fail(s.source, "R", "must be a rotation (orthonormal, det +1): this is not a stereo pair");
  }
  const double baseline = t.norm();
  if (baseline < limits.min_baseline_m || baseline > limits.max_baseline_m) {
    std::ostringstream m;
    m << "gives a baseline of " << baseline << " m, outside " << limits.min_baseline_m << "–" << limits.max_baseline_m
      << " m: this is not a stereo pair";
    fail(s.source, "T", m.str());
  }
  // Side by side: the left camera's centre lies along the right camera's −x.
  if (std::abs(t.x()) < 0.9 * baseline) fail(s.source, "T", "must be a side-by-side baseline (mostly along x)");
  if (t.x() > 0.0) fail(s.source, "T", "puts the right camera left of the left one (cameras swapped?)");
  if (angle_deg(r) > limits.max_axis_angle_deg) {
    std::ostringstream m;
    m << "turns the cameras " << angle_deg(r) << " degrees apart (more than " << limits.max_axis_angle_deg << ")";
    fail(s.source, "R", m.str());
  }

  Eigen::Isometry3d right_T_left = Eigen::Isometry3d::Identity();
  right_T_left.linear() = r;
  right_T_left.translation() = t;
  const Eigen::Isometry3d expected = s.left.room_T_camera * right_T_left.inverse();
  const double position_error = (expected.translation() - s.right.room_T_camera.translation()).norm();
  const double angle_error = angle_deg(expected.linear().transpose() * s.right.room_T_camera.linear());
  if (position_error > limits.max_room_position_error_m || angle_error > limits.max_room_angle_error_deg) {
    std::ostringstream m;
    m << "disagrees with left.room_T_camera and R, T by " << position_error << " m and " << angle_error << " degrees";
    fail(s.source, "right.room_T_camera", m.str());
  }
}

StereoCalibration load_stereo_calibration(const std::filesystem::path& file, cv::Size expected_size,
                                          const StereoPairLimits& limits) {
  const std::string source = file.string();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) throw Error(prefix(source) + "no such calibration file");
  cv::FileStorage fs;
  try {
    if (!fs.open(source, cv::FileStorage::READ | cv::FileStorage::FORMAT_YAML)) {
      throw Error(prefix(source) + "cannot be read as a calibration file");
    }
  } catch (const cv::Exception& e) {
    throw Error(prefix(source) + "malformed YAML (" + e.err + ")");
  }
  if (!fs.root().isMap()) throw Error(prefix(source) + "malformed calibration: expected a map of fields");

  const Reader r(fs, source);
  StereoCalibration s;
  s.source = source;
  s.image_size = {r.integer("image_width"), r.integer("image_height")};
  s.left = read_camera(r, "left", source);
  s.right = read_camera(r, "right", source);
  s.right_R_left = cv::Matx33d(r.matrix("R", 3, 3));
  const cv::Mat t = r.matrix("T", 0, 0, {3});
  s.right_t_left_m = {t.at<double>(0), t.at<double>(1), t.at<double>(2)};
  check_stereo_calibration(s, expected_size, limits);
  return s;
}

void save_stereo_calibration(const StereoCalibration& s, const std::filesystem::path& file) {
  cv::FileStorage fs(file.string(), cv::FileStorage::WRITE | cv::FileStorage::FORMAT_YAML);
  if (!fs.isOpened()) throw Error(file.string() + ": cannot be written");
  fs << "image_width" << s.image_size.width << "image_height" << s.image_size.height;
  for (const auto& [side, c] :
       {std::pair<const char*, const CameraCalibration*>{"left", &s.left}, {"right", &s.right}}) {
    cv::Mat t;
    cv::eigen2cv(Eigen::Matrix4d(c->room_T_camera.matrix()), t);
    fs << side << "{";
    fs << "camera_matrix" << cv::Mat(c->camera_matrix);
    fs << "distortion_coefficients" << cv::Mat(c->distortion, true).reshape(1, 1);
    fs << "room_T_camera" << t;
    fs << "}";
  }
  fs << "R" << cv::Mat(s.right_R_left) << "T" << cv::Mat(s.right_t_left_m);
}

}  // namespace leadtime::vision
