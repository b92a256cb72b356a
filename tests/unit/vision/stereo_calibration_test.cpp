#include "robot_agent/vision/stereo_calibration.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <optional>
#include <string>

#include "shared/core/error.hpp"
#include "tests/support/sim_throws.hpp"

namespace leadtime::vision {
namespace {

namespace fs = std::filesystem;

// A private folder per test holding "calibration.yml".
class CalibrationFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("leadtime_calibration_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
    file_ = dir_ / "calibration.yml";
    good_ = vision_test::sim_calibration();
  }
  void TearDown() override { fs::remove_all(dir_); }

  // The shipped calibration written field by field; an override replaces a
  // field's value, std::nullopt leaves the field out.
  void write(const std::map<std::string, std::optional<cv::Mat>>& overrides = {}) const {
    cv::FileStorage out(file_.string(), cv::FileStorage::WRITE | cv::FileStorage::FORMAT_YAML);
    const auto put = [&](const std::string& full, const std::string& key, const cv::Mat& value) {
      const auto it = overrides.find(full);
      if (it == overrides.end()) {
        out << key << value;
      } else if (it->second) {
        out << key << *it->second;
      }
    };
    out << "image_width" << good_.image_size.width << "image_height" << good_.image_size.height;
    for (const auto& [side, c] :
         {std::pair<std::string, const CameraCalibration*>{"left", &good_.left}, {"right", &good_.right}}) {
      cv::Mat t;
      cv::eigen2cv(Eigen::Matrix4d(c->room_T_camera.matrix()), t);
      out << side << "{";
      put(side + ".camera_matrix", "camera_matrix", cv::Mat(c->camera_matrix));
      put(side + ".distortion_coefficients", "distortion_coefficients", cv::Mat(c->distortion, true).reshape(1, 1));
      put(side + ".room_T_camera", "room_T_camera", t);
      out << "}";
    }
    put("R", "R", cv::Mat(good_.right_R_left));
    put("T", "T", cv::Mat(good_.right_t_left_m));
  }

  // The message load_stereo_calibration refuses the file with.
  std::string refusal(cv::Size expected = {320, 240}) const {
    try {
      (void)load_stereo_calibration(file_, expected);
    } catch (const Error& e) {
      return e.what();
    }
    return "(accepted)";
  }

  fs::path dir_, file_;
  StereoCalibration good_;
};

TEST_F(CalibrationFile, TheShippedSimulatedRigIsASixtyCentimetrePair) {
  EXPECT_EQ(good_.image_size, cv::Size(320, 240));
  EXPECT_NEAR(good_.baseline_m(), 0.60, 1e-3);
  EXPECT_NEAR(good_.left.room_T_camera.translation().x(), -1.6, 1e-9);
  EXPECT_NEAR(good_.left.room_T_camera.translation().y(), 0.3, 1e-9);
  EXPECT_NEAR(good_.right.room_T_camera.translation().y(), -0.3, 1e-9);
  // Both look down the room towards the launcher (+x).
  EXPECT_GT(good_.left.room_T_camera.linear().col(2).x(), 0.98);
  EXPECT_GT(good_.right.room_T_camera.linear().col(2).x(), 0.98);
  EXPECT_EQ(good_.left.distortion.size(), 5u);
}

TEST_F(CalibrationFile, WhatIsSavedLoadsTheSame) {
  save_stereo_calibration(good_, file_);
  const StereoCalibration back = load_stereo_calibration(file_);
  EXPECT_EQ(back.source, file_.string());
  EXPECT_LT(cv::norm(cv::Mat(back.left.camera_matrix), cv::Mat(good_.left.camera_matrix)), 1e-12);
  EXPECT_LT(cv::norm(cv::Mat(back.right_R_left), cv::Mat(good_.right_R_left)), 1e-12);
  EXPECT_LT(cv::norm(back.right_t_left_m - good_.right_t_left_m), 1e-12);
  EXPECT_TRUE(back.right.room_T_camera.isApprox(good_.right.room_T_camera, 1e-12));
  EXPECT_EQ(back.right.distortion, good_.right.distortion);
}

TEST_F(CalibrationFile, RefusesAMissingFile) {
  EXPECT_EQ(refusal(), file_.string() + ": no such calibration file");
}

TEST_F(CalibrationFile, RefusesMalformedYaml) {
  std::ofstream(file_) << "%YAML:1.0\n---\nimage_width: [320, 240\nleft: {camera_matrix: \n";
  const std::string m = refusal();
  EXPECT_EQ(m.rfind(file_.string() + ": malformed YAML", 0), 0u) << m;
  std::ofstream(file_, std::ios::trunc) << "%YAML:1.0\n---\n- 1\n- 2\n";  // well-formed, but a list
  EXPECT_NE(refusal().find("expected a map of fields"), std::string::npos) << refusal();
}

TEST_F(CalibrationFile, RefusesAMissingFieldByName) {
  write({{"right.camera_matrix", std::nullopt}});
  EXPECT_EQ(refusal(), file_.string() + ": field 'right.camera_matrix' is missing");
  write({{"T", std::nullopt}});
  EXPECT_EQ(refusal(), file_.string() + ": field 'T' is missing");
}

TEST_F(CalibrationFile, RefusesAWronglyShapedFieldByName) {
  write({{"right.camera_matrix", cv::Mat(cv::Matx23d(280, 0, 160, 0, 280, 120))}});
  EXPECT_EQ(refusal(), file_.string() + ": field 'right.camera_matrix' must be a 3x3 matrix (has 2x3)");
  write({{"left.room_T_camera", cv::Mat(cv::Matx33d::eye())}});
  EXPECT_EQ(refusal(), file_.string() + ": field 'left.room_T_camera' must be a 4x4 matrix (has 3x3)");
  write({{"left.distortion_coefficients", cv::Mat(cv::Matx13d(-0.06, 0.01, 0.0))}});
  EXPECT_EQ(refusal(), file_.string() +
                           ": field 'left.distortion_coefficients' must be a vector of 4, 5, 8, 12 or 14 numbers "
                           "(has 1x3)");
  // A number where a matrix belongs.
  std::ofstream(file_, std::ios::trunc) << "%YAML:1.0\n---\nimage_width: 320\nimage_height: 240\nleft:\n"
                                           "   camera_matrix: 280\n";
  EXPECT_EQ(refusal(), file_.string() + ": field 'left.camera_matrix' must be a 3x3 matrix");
  std::ofstream(file_, std::ios::trunc) << "%YAML:1.0\n---\nimage_width: wide\nimage_height: 240\n";
  EXPECT_EQ(refusal(), file_.string() + ": field 'image_width' must be an integer");
}

TEST_F(CalibrationFile, RefusesNonFiniteNumbers) {
  cv::Matx33d k = good_.left.camera_matrix;
  k(0, 0) = std::numeric_limits<double>::quiet_NaN();
  write({{"left.camera_matrix", cv::Mat(k)}});
  EXPECT_EQ(refusal(), file_.string() + ": field 'left.camera_matrix' holds a non-finite number");
  write({{"T", cv::Mat(cv::Vec3d(-0.6, std::numeric_limits<double>::infinity(), 0.0))}});
  EXPECT_EQ(refusal(), file_.string() + ": field 'T' holds a non-finite number");
}

TEST_F(CalibrationFile, RefusesAnotherImageSizeThanTheCamerasDeliver) {
  write();
  EXPECT_EQ(refusal({640, 480}),
            file_.string() + ": field 'image_width' declares 320x240 images, the cameras deliver 640x480");
  EXPECT_EQ(refusal(), "(accepted)");
}

TEST_F(CalibrationFile, RefusesAPrincipalPointOutsideTheImage) {
  cv::Matx33d k = good_.right.camera_matrix;
  k(0, 2) = 640.0;  // calibrated at 640×480, say
  write({{"right.camera_matrix", cv::Mat(k)}});
  EXPECT_EQ(refusal(), file_.string() + ": field 'right.camera_matrix' puts the principal point outside the image");
}

TEST_F(CalibrationFile, RefusesAPairWithoutABaseline) {
  write({{"T", cv::Mat(cv::Vec3d(-0.001, 0.0, 0.0))}});
  EXPECT_NE(refusal().find("field 'T' gives a baseline of 0.001 m"), std::string::npos) << refusal();
  EXPECT_NE(refusal().find("not a stereo pair"), std::string::npos);
}

TEST_F(CalibrationFile, RefusesAnRThatIsNotARotation) {
  write({{"R", cv::Mat(cv::Matx33d::eye() * 1.1)}});
  EXPECT_EQ(refusal(),
            file_.string() + ": field 'R' must be a rotation (orthonormal, det +1): this is not a stereo pair");
  write({{"R", cv::Mat(cv::Matx33d(1, 0, 0, 0, 1, 0, 0, 0, -1))}});  // a mirror
  EXPECT_NE(refusal().find("field 'R' must be a rotation"), std::string::npos);
}

TEST_F(CalibrationFile, RefusesSwappedOrStackedCameras) {
  write({{"T", cv::Mat(-good_.right_t_left_m)}});
  EXPECT_EQ(refusal(), file_.string() + ": field 'T' puts the right camera left of the left one (cameras swapped?)");
  write({{"T", cv::Mat(cv::Vec3d(0.0, -0.6, 0.0))}});
  EXPECT_EQ(refusal(), file_.string() + ": field 'T' must be a side-by-side baseline (mostly along x)");
}

TEST_F(CalibrationFile, RefusesCamerasTurnedFarApart) {
  cv::Matx33d r;
  cv::Rodrigues(cv::Vec3d(0.0, 0.7, 0.0), r);  // 40 degrees about the vertical
  write({{"R", cv::Mat(r)}});
  EXPECT_NE(refusal().find("field 'R' turns the cameras 40.1"), std::string::npos) << refusal();
}

TEST_F(CalibrationFile, RefusesRoomPosesThatDisagreeWithTheStereoExtrinsics) {
  Eigen::Isometry3d moved = good_.right.room_T_camera;
  moved.translation().y() -= 0.10;
  cv::Mat t;
  cv::eigen2cv(Eigen::Matrix4d(moved.matrix()), t);
  write({{"right.room_T_camera", t}});
  EXPECT_NE(refusal().find("field 'right.room_T_camera' disagrees with left.room_T_camera and R, T by 0.1 m"),
            std::string::npos)
      << refusal();
  cv::Mat skew = t.clone();
  skew.at<double>(0, 0) = 2.0;
  write({{"right.room_T_camera", skew}});
  EXPECT_NE(refusal().find("field 'right.room_T_camera' must hold a rotation"), std::string::npos) << refusal();
  cv::Mat projective = t.clone();
  projective.at<double>(3, 0) = 0.5;
  write({{"right.room_T_camera", projective}});
  EXPECT_NE(refusal().find("must be a rigid transform (last row 0 0 0 1)"), std::string::npos) << refusal();
}

}  // namespace
}  // namespace leadtime::vision
