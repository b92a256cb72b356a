// leadtime-ball-vision: the remote site's ball vision on a real stereo pair
// (or two recorded videos), for checking a rig before the agent uses it.
// Prints one JSON object per frame pair: the ball in the room frame when
// both cameras saw it, the verdict otherwise, and the flight state.
//
//   leadtime-ball-vision --calibration rig.yml --left /dev/video0 --right /dev/video2 [--frames 500]

#include <chrono>
#include <cstdio>
#include <string>

#include "robot_agent/vision/stereo_ball_tracker.hpp"
#include "robot_agent/vision/stereo_calibration.hpp"
#include "robot_agent/vision/video_capture_source.hpp"
#include "shared/core/clock.hpp"
#include "shared/core/error.hpp"
#include "shared/core/program.hpp"

namespace {

const char* verdict_name(leadtime::vision::BallVerdict v) {
  using leadtime::vision::BallVerdict;
  switch (v) {
    case BallVerdict::seen:
      return "seen";
    case BallVerdict::not_in_left:
      return "not_in_left";
    case BallVerdict::not_in_right:
      return "not_in_right";
    case BallVerdict::no_matching_pair:
      return "no_matching_pair";
    case BallVerdict::bad_frame:
      return "bad_frame";
  }
  return "?";
}

const char* event_name(leadtime::vision::FlightEvent e) {
  using leadtime::vision::FlightEvent;
  switch (e) {
    case FlightEvent::none:
      return "none";
    case FlightEvent::throw_started:
      return "throw_started";
    case FlightEvent::throw_ended:
      return "throw_ended";
  }
  return "?";
}

}  // namespace

int main(int argc, char** argv) {
  leadtime::Program program(
      "leadtime-ball-vision",
      "leadtime-ball-vision: finds the magenta ball with a calibrated stereo pair (V4L2 devices, camera\n"
      "indices or video files) and prints its room-frame position per frame pair as JSON lines.");
  CLI::App& app = program.flags();
  std::string calibration_file, left, right;
  long frames = 0;
  app.add_option("--calibration", calibration_file, "the pair's calibration (OpenCV YAML)")->required();
  app.add_option("--left", left, "left camera: /dev/videoN, an index or a video file")->required();
  app.add_option("--right", right, "right camera")->required();
  app.add_option("--frames", frames, "stop after this many frame pairs (0: until the cameras stop)");
  return program.run(argc, argv, [&] {
    const auto calibration = leadtime::vision::load_stereo_calibration(calibration_file);
    const leadtime::SystemClock clock;
    leadtime::vision::VideoCaptureSource cameras(left, right, clock, {calibration.image_size, 50.0});
    leadtime::vision::StereoBallTracker tracker(calibration);
    leadtime::vision::StereoFrame f;
    for (long n = 0; (frames == 0 || n < frames) && cameras.grab(f); ++n) {
      const auto t0 = std::chrono::steady_clock::now();
      const auto seen = tracker.process(f.left, f.right, f.time);
      const double us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
      std::printf("{\"t_ns\":%lld,\"verdict\":\"%s\"", static_cast<long long>(f.time.count()),
                  verdict_name(seen.verdict));
      if (seen.room_p_m) {
        std::printf(",\"x_m\":%.4f,\"y_m\":%.4f,\"z_m\":%.4f,\"epipolar_px\":%.2f", seen.room_p_m->x(),
                    seen.room_p_m->y(), seen.room_p_m->z(), seen.epipolar_px);
      }
      std::printf(",\"in_flight\":%s,\"event\":\"%s\",\"process_us\":%.0f}\n", seen.in_flight() ? "true" : "false",
                  event_name(seen.flight_event), us);
      std::fflush(stdout);
    }
    return 0;
  });
}
