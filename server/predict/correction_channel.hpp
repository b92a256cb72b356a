#pragma once

// One measurement channel of the corrected prediction (thesis §3.1.1–3.1.2).
// A measurement taken at time t_m is compared with what the upstream estimate
// (the simulation, or for laser the odometry) said for t_m; the error δ is
// low-pass filtered and taken off the upstream estimate now. Because an error
// in heading also bends everything travelled since t_m, the translation since
// the measurement is rotated by the negative heading error (derotation).

#include <chrono>

namespace leadtime::predict {

struct Pose2 {
  double x_m = 0.0;
  double y_m = 0.0;
  double heading_rad = 0.0;
};

class CorrectionChannel {
 public:
  // `time_constant`: of the first-order low-pass on δ; a rarer channel wants a
  // slower filter so its steps are not felt.
  explicit CorrectionChannel(std::chrono::duration<double> time_constant) noexcept;
  CorrectionChannel() noexcept : CorrectionChannel(std::chrono::duration<double>{0.1}) {}

  // A measurement and what upstream said for the same instant.
  void measure(const Pose2& upstream_at_measurement, const Pose2& measured) noexcept;
  // Moves the filtered error toward the newest δ over `dt`.
  void step(std::chrono::duration<double> dt) noexcept;
  // The upstream estimate for now, corrected.
  [[nodiscard]] Pose2 apply(const Pose2& upstream_now) const noexcept;

  void reset() noexcept;

 private:
  double time_constant_s_;
  bool has_measurement_ = false;
  Pose2 reference_;  // upstream at the newest measurement's time
  Pose2 target_;     // δ of the newest measurement
  Pose2 filtered_;   // LP(δ)
};

}  // namespace leadtime::predict
