#pragma once

// The poses a driving site reports, kept for a driving-course run
// (server/experiments/course_monitor.hpp) while one asks for them: ground
// truth once any has come (a simulated robot), odometry before; at most
// `limit` between takes, the oldest going first.

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace leadtime::server {

// A pose the robot site reported: its ground truth when it is a simulation
// that sends one, else its odometry.
struct ReportedPose {
  std::chrono::nanoseconds measured_at{0};  // the site's clock
  double x_m = 0.0;
  double y_m = 0.0;
  double heading_rad = 0.0;
  double speed_mps = 0.0;
  bool ground_truth = false;
  std::uint32_t collisions = 0;  // ground truth: the site's count
};

class PoseLog {
 public:
  static constexpr std::size_t limit = 2048;  // 100 s of poses at 20 Hz

  // Off: none kept, and the kept ones dropped.
  void keep(bool on) {
    on_ = on;
    poses_.clear();
    if (on) poses_.reserve(limit);
  }
  [[nodiscard]] bool keeping() const noexcept { return on_; }
  void add(const ReportedPose& p) {
    if (!on_) return;
    if (poses_.size() >= limit) poses_.erase(poses_.begin());
    poses_.push_back(p);
  }
  [[nodiscard]] std::vector<ReportedPose> take() {
    std::vector<ReportedPose> taken;
    taken.swap(poses_);
    if (on_) poses_.reserve(limit);
    return taken;
  }

 private:
  bool on_ = false;
  std::vector<ReportedPose> poses_;
};

}  // namespace leadtime::server
