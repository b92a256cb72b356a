#pragma once

// Where stereo frame pairs come from: the simulated rig or two real cameras
// (cv::VideoCapture). The tracker does not care which.

#include <chrono>
#include <cstdint>
#include <opencv2/core.hpp>

namespace leadtime::vision {

struct StereoFrame {
  cv::Mat left;                      // 8-bit BGR
  cv::Mat right;                     // 8-bit BGR
  std::chrono::nanoseconds time{0};  // exposure time: its middle (simulation), the grab (real cameras)
  std::uint64_t index = 0;           // frames delivered before this one
};

class CameraSource {
 public:
  virtual ~CameraSource() = default;
  // The next synchronised pair into `frame` (reusing its images); false when
  // the source has ended or a camera failed to deliver.
  [[nodiscard]] virtual bool grab(StereoFrame& frame) = 0;
};

}  // namespace leadtime::vision
