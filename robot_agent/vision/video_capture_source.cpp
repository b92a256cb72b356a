#include "robot_agent/vision/video_capture_source.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <system_error>

#include "shared/core/error.hpp"

namespace leadtime::vision {
namespace {

bool is_index(const std::string& device) {
  return !device.empty() && device.size() < 4 &&
         std::all_of(device.begin(), device.end(), [](unsigned char c) { return std::isdigit(c) != 0; });
}

void open_camera(cv::VideoCapture& cap, const std::string& role, const std::string& device,
                 const CaptureSettings& settings) {
  const std::string who = "camera '" + role + "' (" + device + ")";
  if (device.empty()) throw Error("camera '" + role + "': no device given");
  try {
    if (is_index(device)) {
      cap.open(std::stoi(device), cv::CAP_ANY);
    } else {
      std::error_code ec;
      if (!std::filesystem::exists(device, ec)) throw Error(who + ": no such device or file");
      const bool v4l2 = device.rfind("/dev/", 0) == 0;
      cap.open(device, v4l2 ? cv::CAP_V4L2 : cv::CAP_ANY);
    }
  } catch (const cv::Exception& e) {
    throw Error(who + ": cannot be opened (" + e.err + ")");
  }
  if (!cap.isOpened()) throw Error(who + ": cannot be opened as a camera (busy, no permission, or not a camera?)");
  cap.set(cv::CAP_PROP_FRAME_WIDTH, settings.image_size.width);
  cap.set(cv::CAP_PROP_FRAME_HEIGHT, settings.image_size.height);
  cap.set(cv::CAP_PROP_FPS, settings.frame_rate_hz);
  const int width = static_cast<int>(std::lround(cap.get(cv::CAP_PROP_FRAME_WIDTH)));
  const int height = static_cast<int>(std::lround(cap.get(cv::CAP_PROP_FRAME_HEIGHT)));
  if (width != settings.image_size.width || height != settings.image_size.height) {
    throw Error(who + ": delivers " + std::to_string(width) + "x" + std::to_string(height) +
                " images, the calibration is for " + std::to_string(settings.image_size.width) + "x" +
                std::to_string(settings.image_size.height));
  }
}

}  // namespace

VideoCaptureSource::VideoCaptureSource(const std::string& left_device, const std::string& right_device,
                                       const Clock& clock, const CaptureSettings& settings)
    : clock_(clock), settings_(settings) {
  if (left_device == right_device) throw Error("camera 'right' (" + right_device + "): the same device as 'left'");
  open_camera(left_, "left", left_device, settings_);
  open_camera(right_, "right", right_device, settings_);
}

bool VideoCaptureSource::grab(StereoFrame& frame) {
  try {
    if (!left_.grab() || !right_.grab()) return false;
    frame.time = clock_.now();
    if (!left_.retrieve(frame.left) || !right_.retrieve(frame.right)) return false;
  } catch (const cv::Exception&) {
    return false;
  }
  if (frame.left.size() != settings_.image_size || frame.right.size() != settings_.image_size ||
      frame.left.type() != CV_8UC3 || frame.right.type() != CV_8UC3) {
    return false;
  }
  frame.index = delivered_++;
  return true;
}

}  // namespace leadtime::vision
