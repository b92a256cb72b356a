#pragma once

// The remote site's ball vision (thesis §4.0.1): a stereo frame pair and its
// time in, the ball's position in the room frame (if both cameras saw it and
// the two sightings agree) and whether a throw is in flight out. What the
// ball EKF takes as its measurement.
//
//   StereoBallTracker tracker(load_stereo_calibration("shared/data/calibrations/sim_stereo.yml"));
//   const BallObservation seen = tracker.process(frame.left, frame.right, frame.time);
//   if (seen.room_p_m) ekf.update(*seen.room_p_m, seen.time);
//   if (seen.flight_event == FlightEvent::throw_started) ...

#include <Eigen/Core>
#include <chrono>
#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>

#include "robot_agent/vision/ball_detector.hpp"
#include "robot_agent/vision/flight_monitor.hpp"
#include "robot_agent/vision/stereo_calibration.hpp"
#include "robot_agent/vision/stereo_geometry.hpp"

namespace leadtime::vision {

struct VisionParams {
  BallColour colour;
  BlobLimits blobs;
  TriangulationLimits triangulation;
  FlightParams flight;
};

enum class BallVerdict : std::uint8_t {
  seen,
  not_in_left,       // no plausible blob in the left image
  not_in_right,      // … in the right image
  no_matching_pair,  // blobs in both, but no pair on the same row that triangulates in range
  bad_frame,         // an image empty, of the wrong size or type
};

struct BallObservation {
  std::chrono::nanoseconds time{0};
  BallVerdict verdict = BallVerdict::bad_frame;
  std::optional<Eigen::Vector3d> room_p_m;  // the ball's centre in the room frame
  double epipolar_px = 0.0;                 // of the chosen pair
  double reprojection_px = 0.0;
  cv::Point2d left_px, right_px;  // the chosen pair's image points
  FlightPhase flight_phase = FlightPhase::waiting;
  FlightEvent flight_event = FlightEvent::none;
  std::chrono::nanoseconds throw_start{0};  // of the current or last flight

  [[nodiscard]] bool in_flight() const noexcept { return flight_phase == FlightPhase::in_flight; }
};

struct TrackerCounts {
  std::uint64_t frames = 0;
  std::uint64_t seen = 0;
  std::uint64_t not_in_left = 0;
  std::uint64_t not_in_right = 0;
  std::uint64_t no_matching_pair = 0;
  std::uint64_t bad_frames = 0;
};

class StereoBallTracker {
 public:
  explicit StereoBallTracker(const StereoCalibration& calibration, const VisionParams& params = {});

  [[nodiscard]] BallObservation process(const cv::Mat& left_bgr, const cv::Mat& right_bgr,
                                        std::chrono::nanoseconds time) noexcept;

  // Forget the flight (a new session or trial).
  void reset_flight() noexcept { flight_ = FlightState{}; }

  [[nodiscard]] const StereoGeometry& geometry() const noexcept { return geometry_; }
  [[nodiscard]] const FlightState& flight() const noexcept { return flight_; }
  [[nodiscard]] const TrackerCounts& counts() const noexcept { return counts_; }

 private:
  [[nodiscard]] BallVerdict locate(const cv::Mat& left_bgr, const cv::Mat& right_bgr, BallObservation& out) noexcept;

  VisionParams params_;
  StereoGeometry geometry_;
  BallDetector left_detector_;
  BallDetector right_detector_;
  FlightState flight_;
  TrackerCounts counts_;
};

}  // namespace leadtime::vision
