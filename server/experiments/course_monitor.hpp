#pragma once

// One driving-course run watched from the poses the robot site reports
// (thesis §3.6: "number of collisions and time to complete a given obstacle
// course"). Between runs it says whether the robot stands at the course's
// start, stopped; during a run it follows every pose — the simulated site's
// ground truth when it sends one, else the measured odometry — and ends the
// run when the robot's centre crosses the finish line from the start's side,
// or when the time limit passes.
//
// Per run it gives: whether the course was completed; the course time, from
// the robot's first motion to the crossing, on the site's own clock and
// interpolated between poses (so the link's delay does not enter it); the
// collisions (the simulated site's own count when it keeps one, else contacts
// of the robot disc with the map grown by its radius); the closest approach,
// the smallest gap between the robot disc and anything, checked every
// centimetre along the path; and the path's length.
//
// Pure: fed poses, it computes; no clock of its own.

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "shared/world/collision_world.hpp"
#include "shared/world/world_map.hpp"

namespace leadtime::server::experiments {

struct CourseParams {
  double start_radius_m = 0.5;            // the centre this near the start pose
  double start_heading_tolerance_rad = 0.5235987755982988;  // 30°
  double stopped_speed_mps = 0.05;        // and slower than this
  double departure_m = 0.02;              // moved this far from where it stood at "go": it left
  std::chrono::nanoseconds time_limit{std::chrono::seconds(180)};  // from "go" (server clock)
  double path_step_m = 0.01;              // clearance sampled along the path this often
  double contact_release_m = 0.005;       // measured poses: free again beyond this gap
};

// One pose as the site reported it.
struct CoursePose {
  std::chrono::nanoseconds measured_at{0};  // the site's clock
  double x_m = 0.0;
  double y_m = 0.0;
  double heading_rad = 0.0;
  double speed_mps = 0.0;  // measured poses; ground truth: from consecutive poses
  bool ground_truth = false;
  std::uint32_t collisions = 0;  // ground truth: the site's count since it started
};

struct CourseResult {
  bool completed = false;
  double course_time_s = 0.0;  // completed runs only
  double departure_s = 0.0;    // from the first pose after "go" to the first motion, site clock
  std::uint32_t collisions = 0;
  double closest_m = 0.0;      // negative: the disc overlapped something (a contact)
  std::string closest_to;      // what it came closest to (the room's name: a wall)
  double path_m = 0.0;
  std::string pose_source;     // "ground_truth" or "measured"
  std::string reason;          // an incomplete run: why

  // The trial's outcome as the trials table keeps it (docs/protocols.md).
  [[nodiscard]] std::string outcome_json() const;
};

class CourseMonitor {
 public:
  // `world` must outlive the monitor.
  CourseMonitor(world::Course course, const world::CollisionWorld& world, CourseParams params = {});

  // The newest pose, between runs: at the start and stopped?
  [[nodiscard]] bool at_start(const CoursePose& p) const noexcept;
  // "Go" at `now` (server clock): the run begins.
  void begin(std::chrono::nanoseconds now);
  // During a run, each pose in the order measured; `now` is the server's
  // clock. The result once the run is over (then the monitor is idle again).
  [[nodiscard]] std::optional<CourseResult> update(const CoursePose& p, std::chrono::nanoseconds now);
  // No pose came, yet the time limit passed: the run is over, incomplete.
  [[nodiscard]] std::optional<CourseResult> check_time(std::chrono::nanoseconds now);
  [[nodiscard]] bool running() const noexcept { return running_; }
  // The run is dropped without a result (its trial was aborted: the operator left).
  void cancel() noexcept { running_ = false; }
  [[nodiscard]] const world::Course& course() const noexcept { return course_; }
  [[nodiscard]] const CourseParams& params() const noexcept { return params_; }

 private:
  // Side of the finish line's supporting line: positive on the start's side.
  [[nodiscard]] double side(double x_m, double y_m) const noexcept;
  void follow(const CoursePose& from, const CoursePose& to);
  [[nodiscard]] CourseResult finish(bool completed, std::string reason);

  world::Course course_;
  const world::CollisionWorld& world_;
  CourseParams params_;
  double start_side_sign_ = 1.0;

  bool running_ = false;
  std::chrono::nanoseconds go_{0};
  std::optional<CoursePose> first_;  // the first pose of the run
  std::optional<CoursePose> last_;
  std::optional<std::chrono::nanoseconds> departed_at_;
  std::optional<std::chrono::nanoseconds> crossed_at_;
  std::uint32_t contacts_ = 0;  // measured poses
  bool in_contact_ = false;
  double closest_m_ = 0.0;
  double closest_x_m_ = 0.0;
  double closest_y_m_ = 0.0;
  double path_m_ = 0.0;
};

}  // namespace leadtime::server::experiments
