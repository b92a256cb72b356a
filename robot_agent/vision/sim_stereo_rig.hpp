#pragma once

// The simulated stereo rig: real 320×240 8-bit BGR frames of the catching
// room with the ball in them, through the same calibration the tracker uses.
// Per image: the room's background (SimRoomView), the ball drawn as a disc
// of its projected radius, super-sampled so its edge is anti-aliased, at
// several instants across the exposure and blended (motion blur along the
// image velocity), then Gaussian sensor noise from an RNG seeded by the
// seed, the frame index and the camera: a frame is the same whenever and in
// whatever order it is rendered.

#include <Eigen/Core>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>

#include "robot_agent/vision/camera_source.hpp"
#include "robot_agent/vision/sim_room_view.hpp"
#include "robot_agent/vision/stereo_calibration.hpp"
#include "robot_agent/vision/stereo_geometry.hpp"

namespace leadtime::vision {

// Where the ball's centre is at a time; nothing when there is no ball.
using BallPath = std::function<std::optional<Eigen::Vector3d>(std::chrono::nanoseconds)>;

struct SimCameraParams {
  std::chrono::nanoseconds exposure{std::chrono::milliseconds(8)};
  int blur_steps = 12;       // instants across the exposure
  int supersampling = 6;     // per pixel and axis, for the ball's edge
  double noise_sigma = 2.5;  // [0–255 levels], per channel
  double ball_radius_m = 0.035;
  cv::Vec3f ball_bgr{216, 41, 230};  // 0xe629d8
  std::uint64_t seed = 1;
};

class SimStereoRig {
 public:
  SimStereoRig(const StereoCalibration& calibration, const SimScene& scene, const SimCameraParams& params = {});

  // One camera's frame exposed around `time`.
  [[nodiscard]] cv::Mat render(Side side, std::chrono::nanoseconds time, const BallPath& ball,
                               std::uint64_t frame_index) const;
  [[nodiscard]] StereoFrame render_pair(std::chrono::nanoseconds time, const BallPath& ball,
                                        std::uint64_t frame_index) const;

  [[nodiscard]] const StereoGeometry& geometry() const noexcept { return geometry_; }
  [[nodiscard]] const SimCameraParams& params() const noexcept { return params_; }
  [[nodiscard]] const SimRoomView& view(Side side) const noexcept { return side == Side::left ? left_ : right_; }

 private:
  SimCameraParams params_;
  StereoGeometry geometry_;
  SimRoomView left_;
  SimRoomView right_;
};

// Frames every `period` from `start`, `frames` of them, from the rig.
class SimulatedCameraSource final : public CameraSource {
 public:
  SimulatedCameraSource(std::shared_ptr<const SimStereoRig> rig, BallPath ball, std::chrono::nanoseconds start,
                        std::uint64_t frames, std::chrono::nanoseconds period = std::chrono::milliseconds(20));

  [[nodiscard]] bool grab(StereoFrame& frame) override;

 private:
  std::shared_ptr<const SimStereoRig> rig_;
  BallPath ball_;
  std::chrono::nanoseconds start_;
  std::chrono::nanoseconds period_;
  std::uint64_t frames_;
  std::uint64_t next_ = 0;
};

}  // namespace leadtime::vision
