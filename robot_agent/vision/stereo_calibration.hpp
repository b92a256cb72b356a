#pragma once

// The stereo pair's calibration (thesis §4.0.1: two cameras, 60 cm baseline,
// 320×240), in OpenCV's YAML format (cv::FileStorage), read once at start-up:
//
//   image_width: 320            image_height: 240
//   left:  { camera_matrix: 3x3, distortion_coefficients: 1xN, room_T_camera: 4x4 }
//   right: { camera_matrix: 3x3, distortion_coefficients: 1xN, room_T_camera: 4x4 }
//   R: 3x3, T: 3x1              (OpenCV's stereoCalibrate: x_right = R·x_left + T, metres)
//
// Camera frames are OpenCV's (x right, y down, z along the optical axis); the
// room frame is the floor frame of shared/data/maps/catching.map (x from the arm towards
// the launcher, y left, z up). `room_T_camera` places each camera in the room
// so triangulated points come out in the room frame. The stereo extrinsics
// R, T are what triangulation uses (the left camera's room pose places the
// pair); the right camera's room pose must agree with them.

#include <Eigen/Geometry>
#include <filesystem>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace leadtime::vision {

struct CameraCalibration {
  cv::Matx33d camera_matrix = cv::Matx33d::eye();  // [px]
  std::vector<double> distortion;                  // OpenCV's 4, 5, 8, 12 or 14 coefficients
  Eigen::Isometry3d room_T_camera = Eigen::Isometry3d::Identity();
};

struct StereoCalibration {
  std::string source;  // the file it came from (for messages)
  cv::Size image_size{320, 240};
  CameraCalibration left;
  CameraCalibration right;
  cv::Matx33d right_R_left = cv::Matx33d::eye();  // "R"
  cv::Vec3d right_t_left_m{0.0, 0.0, 0.0};        // "T"

  [[nodiscard]] double baseline_m() const noexcept { return cv::norm(right_t_left_m); }
};

// What a pair must satisfy beyond well-formed fields.
struct StereoPairLimits {
  double min_baseline_m = 0.05;
  double max_baseline_m = 5.0;
  double rotation_tolerance = 1e-4;         // |RᵀR − I| and |det R − 1| (6 written digits pass)
  double max_axis_angle_deg = 30.0;         // between the two optical axes
  double max_room_position_error_m = 0.02;  // right.room_T_camera against left and R, T
  double max_room_angle_error_deg = 1.0;
};

// Reads and checks a calibration. Throws leadtime::Error naming the file and
// the field at fault: a missing or unreadable file, malformed YAML, a missing
// or wrongly shaped field, a non-finite number, an image size other than
// `expected_size`, or a pair that is not a side-by-side stereo pair (baseline
// too short or long, R not a rotation, axes far apart, cameras swapped, room
// poses that disagree with R, T).
[[nodiscard]] StereoCalibration load_stereo_calibration(const std::filesystem::path& file,
                                                        cv::Size expected_size = {320, 240},
                                                        const StereoPairLimits& limits = {});

// The same checks on a calibration built in code; messages name `calibration.source`.
void check_stereo_calibration(const StereoCalibration& calibration, cv::Size expected_size,
                              const StereoPairLimits& limits = {});

// Writes the format load_stereo_calibration reads.
void save_stereo_calibration(const StereoCalibration& calibration, const std::filesystem::path& file);

}  // namespace leadtime::vision
