#include "robot_agent/vision/stereo_ball_tracker.hpp"

namespace leadtime::vision {

StereoBallTracker::StereoBallTracker(const StereoCalibration& calibration, const VisionParams& params)
    : params_(params),
      geometry_(calibration),
      left_detector_(calibration.image_size, params.colour, params.blobs),
      right_detector_(calibration.image_size, params.colour, params.blobs) {}

BallVerdict StereoBallTracker::locate(const cv::Mat& left_bgr, const cv::Mat& right_bgr,
                                      BallObservation& out) noexcept {
  const DetectionResult left = left_detector_.detect(left_bgr);
  const DetectionResult right = right_detector_.detect(right_bgr);
  if (left.verdict == Detection::bad_frame || right.verdict == Detection::bad_frame) return BallVerdict::bad_frame;
  if (!left.found()) return BallVerdict::not_in_left;
  if (!right.found()) return BallVerdict::not_in_right;

  // Of every left–right pairing, the one whose rows agree best (a blob seen
  // by one camera only, such as a distractor, finds no partner on its row).
  bool any = false;
  StereoPoint best;
  for (std::size_t i = 0; i < left.count; ++i) {
    for (std::size_t j = 0; j < right.count; ++j) {
      const StereoPoint p =
          geometry_.triangulate(left.candidates[i].centre_px, right.candidates[j].centre_px, params_.triangulation);
      if (!p.ok() || (any && p.epipolar_px >= best.epipolar_px)) continue;
      any = true;
      best = p;
      out.left_px = left.candidates[i].centre_px;
      out.right_px = right.candidates[j].centre_px;
    }
  }
  if (!any) return BallVerdict::no_matching_pair;
  out.room_p_m = best.room_p_m;
  out.epipolar_px = best.epipolar_px;
  out.reprojection_px = best.reprojection_px;
  return BallVerdict::seen;
}

BallObservation StereoBallTracker::process(const cv::Mat& left_bgr, const cv::Mat& right_bgr,
                                           std::chrono::nanoseconds time) noexcept {
  BallObservation out;
  out.time = time;
  out.verdict = locate(left_bgr, right_bgr, out);
  if (out.verdict != BallVerdict::seen) out.room_p_m.reset();

  flight_ = step(params_.flight, flight_, time, out.room_p_m);
  out.flight_phase = flight_.phase;
  out.flight_event = flight_.event;
  out.throw_start = flight_.throw_start;

  counts_.frames += 1;
  switch (out.verdict) {
    case BallVerdict::seen:
      counts_.seen += 1;
      break;
    case BallVerdict::not_in_left:
      counts_.not_in_left += 1;
      break;
    case BallVerdict::not_in_right:
      counts_.not_in_right += 1;
      break;
    case BallVerdict::no_matching_pair:
      counts_.no_matching_pair += 1;
      break;
    case BallVerdict::bad_frame:
      counts_.bad_frames += 1;
      break;
  }
  return out;
}

}  // namespace leadtime::vision
