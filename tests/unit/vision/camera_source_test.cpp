#include "robot_agent/vision/camera_source.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <memory>
#include <opencv2/videoio.hpp>
#include <string>
#include <unistd.h>

#include "robot_agent/vision/sim_stereo_rig.hpp"
#include "robot_agent/vision/stereo_ball_tracker.hpp"
#include "robot_agent/vision/video_capture_source.hpp"
#include "shared/core/clock.hpp"
#include "shared/core/error.hpp"
#include "tests/support/sim_throws.hpp"

namespace leadtime::vision {
namespace {

using namespace std::chrono_literals;

std::string refusal(const std::string& left, const std::string& right) {
  const VirtualClock clock;
  try {
    VideoCaptureSource source(left, right, clock);
  } catch (const Error& e) {
    return e.what();
  }
  return "(opened)";
}

TEST(StereoCameraSource, AMissingDeviceIsAnErrorNamingIt) {
  EXPECT_EQ(refusal("/dev/video-leadtime-missing-0", "/dev/video-leadtime-missing-1"),
            "camera 'left' (/dev/video-leadtime-missing-0): no such device or file");
  EXPECT_EQ(refusal("", "/dev/video-leadtime-missing-1"), "camera 'left': no device given");
  EXPECT_EQ(refusal("/dev/video-leadtime-missing-0", "/dev/video-leadtime-missing-0"),
            "camera 'right' (/dev/video-leadtime-missing-0): the same device as 'left'");
}

TEST(StereoCameraSource, SomethingThatIsNotACameraIsAnErrorNamingIt) {
  // /dev/null exists but is no V4L2 camera.
  const std::string m = refusal("/dev/null", "/dev/video-leadtime-missing-1");
  EXPECT_EQ(m.rfind("camera 'left' (/dev/null): cannot be opened", 0), 0u) << m;
}

// Two recorded videos (OpenCV's own MJPEG writer) of the simulated rig play
// through VideoCaptureSource into the tracker like live cameras.
TEST(StereoCameraSource, RecordedVideosPlayThroughTheSamePipeline) {
  const auto dir = std::filesystem::temp_directory_path() / ("leadtime_videos_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string left_file = (dir / "left.avi").string(), right_file = (dir / "right.avi").string();
  const StereoCalibration calibration = vision_test::sim_calibration();
  const SimStereoRig rig(calibration, vision_test::catching_scene());
  const Eigen::Vector3d ball(1.5, 0.1, 1.4);
  {
    const int mjpg = cv::VideoWriter::fourcc('M', 'J', 'P', 'G');
    cv::VideoWriter l(left_file, cv::CAP_OPENCV_MJPEG, mjpg, 50.0, calibration.image_size);
    cv::VideoWriter r(right_file, cv::CAP_OPENCV_MJPEG, mjpg, 50.0, calibration.image_size);
    ASSERT_TRUE(l.isOpened() && r.isOpened());
    for (std::uint64_t k = 0; k < 5; ++k) {
      const StereoFrame f = rig.render_pair(20ms * static_cast<int>(k), [&](auto) { return std::optional(ball); }, k);
      l.write(f.left);
      r.write(f.right);
    }
  }
  VirtualClock clock(1s);
  VideoCaptureSource cameras(left_file, right_file, clock);
  StereoBallTracker tracker(calibration);
  StereoFrame f;
  int frames = 0, seen = 0;
  while (cameras.grab(f)) {
    ++frames;
    EXPECT_EQ(f.time, 1s);
    const BallObservation o = tracker.process(f.left, f.right, f.time + 20ms * frames);
    if (o.room_p_m && (*o.room_p_m - ball).norm() < 0.02) ++seen;
  }
  std::filesystem::remove_all(dir);
  EXPECT_EQ(frames, 5);
  EXPECT_EQ(seen, 5);  // JPEG's colour blur and all
}

TEST(StereoCameraSource, TheSimulatedRigDeliversPairsAtFiftyHertz) {
  auto rig = std::make_shared<const SimStereoRig>(vision_test::sim_calibration(), vision_test::catching_scene());
  const auto ball = vision_test::BallisticThrow::into({0.4, 0.0, 1.2}, 0.8, 0s);
  SimulatedCameraSource source(rig, ball.path(), 1s, 3);
  CameraSource& cameras = source;
  StereoFrame f;
  for (std::uint64_t k = 0; k < 3; ++k) {
    ASSERT_TRUE(cameras.grab(f));
    EXPECT_EQ(f.index, k);
    EXPECT_EQ(f.time, 1s + 20ms * static_cast<int>(k));
    EXPECT_EQ(f.left.size(), cv::Size(320, 240));
    EXPECT_EQ(f.right.type(), CV_8UC3);
  }
  EXPECT_FALSE(cameras.grab(f));
}

}  // namespace
}  // namespace leadtime::vision
