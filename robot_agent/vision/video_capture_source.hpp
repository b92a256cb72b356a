#pragma once

// Two real cameras through cv::VideoCapture (V4L2 devices such as
// /dev/video0, a camera index such as "1", or a recorded video file), asked
// for the calibration's image size at 50 Hz. Opening checks every device
// and refuses with a leadtime::Error naming the one at fault. Both cameras
// are grabbed before either is decoded so the pair is as close in time as
// the drivers allow; the pair's time is the clock's at the grab.

#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>
#include <string>

#include "robot_agent/vision/camera_source.hpp"
#include "shared/core/clock.hpp"

namespace leadtime::vision {

struct CaptureSettings {
  cv::Size image_size{320, 240};
  double frame_rate_hz = 50.0;
};

class VideoCaptureSource final : public CameraSource {
 public:
  // Throws leadtime::Error naming the device: missing, cannot be opened, or
  // not delivering `settings.image_size`.
  VideoCaptureSource(const std::string& left_device, const std::string& right_device, const Clock& clock,
                     const CaptureSettings& settings = {});

  [[nodiscard]] bool grab(StereoFrame& frame) override;

 private:
  const Clock& clock_;
  CaptureSettings settings_;
  cv::VideoCapture left_;
  cv::VideoCapture right_;
  std::uint64_t delivered_ = 0;
};

}  // namespace leadtime::vision
