#pragma once

// The command-transform stage of a catching session (docs/catching.md,
// thesis §4.6), between the operator's input and the arm's command: every
// operator target feeds the on-line minimum-jerk endpoint predictor
// (server/intent/endpoint_predictor.hpp), and its prediction is compared with
// the ball's expected trajectory to detect a catch attempt
// (intent_detector.hpp). What the arm is then sent depends on the system:
//   A  the operator's own target; the prediction and the detection are
//      computed and recorded only;
//   B  the predicted endpoint, once there is one, instead of the target;
//   C  semi-automatic: from a detected attempt until the ball has passed,
//      the stage has the arm: its setpoint is the point of the ball's
//      expected path closest to the can's present rim, chosen again with
//      every command as the estimate improves (takeover_point); then the
//      operator has it back. In informed mode the console colours the can;
//   D  as C for the arm, but the console is shown the arm the operator's own
//      targets would have moved (the session runs a second, uncorrected
//      model for that).
//
// Runs on the session's io thread with every operator target; update() is
// noexcept and allocates nothing (the predictor's and the trajectory's
// buffers are sized at construction).

#include <Eigen/Core>
#include <array>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string_view>

#include "server/intent/endpoint_predictor.hpp"
#include "server/intent/intent_detector.hpp"
#include "shared/models/ball_filter.hpp"

namespace leadtime::server {

enum class AssistSystem : std::uint8_t { A, B, C, D };

// What the operator's targets come from, for the predictor's noise model:
// a hand-held device sampled fast (a haptic device, and every console
// input), or an XR controller (its own 72–90 Hz, about 1.5 mm of jitter).
enum class HandInput : std::uint8_t { device, xr };

// `xr` for the input source "xr", `device` for every other.
[[nodiscard]] HandInput hand_input_of(std::string_view source) noexcept;
[[nodiscard]] std::string_view to_string(HandInput input) noexcept;

// "A" … "D"; nullopt for any other name.
[[nodiscard]] std::optional<AssistSystem> assist_system(std::string_view name) noexcept;
[[nodiscard]] std::string_view to_string(AssistSystem s) noexcept;

struct AssistanceParams {
  intent::EndpointPredictorParams predictor;                                                    // HandInput::device
  intent::EndpointPredictorParams xr_predictor = intent::EndpointPredictorParams::for_xr_controller();  // HandInput::xr
  intent::IntentParams intent;
  std::chrono::nanoseconds trajectory_step{std::chrono::milliseconds(20)};  // the expected trajectory's sampling
  std::size_t trajectory_points = 75;                                        // 1.5 s of it
  // C, D: the operator has the arm back once the ball has passed the can
  // (its path's nearest point to the rim is where the ball already is), at
  // the latest this long after it passed the predicted endpoint, or at once
  // when the throw is over.
  std::chrono::nanoseconds release_after{std::chrono::milliseconds(150)};
};

// What the stage knows after the newest target.
struct AssistanceView {
  AssistSystem system = AssistSystem::A;
  HandInput input = HandInput::device;  // the newest target's, whose predictor made `prediction`
  intent::EndpointPrediction prediction;
  bool catch_attempt = false;           // detected for the ball in flight
  std::chrono::nanoseconds detected_at{0};
  double remaining_ball_m = 0.0;        // at the detection: the ball's way to the closest point
  double remaining_ball_s = 0.0;
  std::uint64_t targets = 0;            // operator targets seen
  std::uint64_t refused = 0;            // of those, samples the predictor refused
  bool in_control = false;              // C, D: the stage has the arm
  std::uint64_t takeovers = 0;
};

// A first detection, for the session's record.
struct CatchAttempt {
  std::chrono::nanoseconds detected_at{0};
  Eigen::Vector3d endpoint_m = Eigen::Vector3d::Zero();
  double distance_m = 0.0;  // endpoint to the trajectory
  double remaining_ball_m = 0.0;
  double remaining_ball_s = 0.0;
};

class Assistance {
 public:
  // `start` anchors the predictor's seconds (steady, server clock). Throws
  // leadtime::Error for parameters that cannot be used.
  Assistance(const AssistanceParams& params, const models::BallFilterParams& ball, std::chrono::nanoseconds start);

  void set_system(AssistSystem s) noexcept { view_.system = s; }
  // Targets are for the can's base; the ball is caught at its rim, this far
  // from the base (room frame, the can as a target holds it). The detection
  // compares the predicted endpoint plus this with the ball's path.
  void set_rim_offset(const Eigen::Vector3d& offset_m) noexcept { rim_offset_m_ = offset_m; }
  [[nodiscard]] AssistSystem system() const noexcept { return view_.system; }

  // One operator target (room frame, before the walls) received at `now`,
  // from `input`. Each kind of input has a predictor of its own, tuned to
  // its rate and noise; a target from the other kind starts that one
  // afresh. A first catch-attempt detection for the ball in flight is
  // handed back.
  [[nodiscard]] std::optional<CatchAttempt> on_target(std::chrono::nanoseconds now, const Eigen::Vector3d& target_m,
                                                      HandInput input = HandInput::device) noexcept;
  // The newest ball estimate (server clock) and whether that ball flies;
  // a new throw number starts a new detection.
  void on_ball(const models::BallEstimate& estimate, bool in_flight, std::uint32_t throw_number) noexcept;

  // What the arm is sent for the operator's target `target_m` (A, B; and C,
  // D while the operator has the arm).
  [[nodiscard]] Eigen::Vector3d setpoint(const Eigen::Vector3d& target_m) const noexcept;
  // C, D, at `now` (the command's time): whether the stage has the arm, and
  // then the point of the ball's expected path nearest `rim_m`, the can's
  // rim now. Releases the arm once the ball has passed. Null: the operator has it.
  [[nodiscard]] std::optional<Eigen::Vector3d> takeover_point(std::chrono::nanoseconds now, const Eigen::Vector3d& rim_m) noexcept;
  // The throw is over (its outcome came): the operator has the arm back.
  void throw_over() noexcept { release(); }
  [[nodiscard]] const AssistanceView& view() const noexcept { return view_; }

 private:
  [[nodiscard]] double seconds(std::chrono::nanoseconds t) const noexcept;
  [[nodiscard]] bool takes_over() const noexcept { return view_.system == AssistSystem::C || view_.system == AssistSystem::D; }
  void release() noexcept { view_.in_control = false; }

  AssistanceParams params_;
  models::BallFilterParams ball_params_;
  std::chrono::nanoseconds start_;
  intent::EndpointPredictor predictor_;     // HandInput::device
  intent::EndpointPredictor xr_predictor_;  // HandInput::xr
  intent::IntentDetector detector_;
  std::array<intent::TimedPoint, 128> trajectory_{};
  std::size_t trajectory_size_ = 0;
  bool ball_in_flight_ = false;
  std::uint32_t throw_number_ = 0;
  double throw_seen_s_ = 0.0;  // the throw's first estimate, when it was measured
  double passed_at_s_ = 0.0;   // C, D: when the ball passes the predicted endpoint
  double release_at_s_ = 0.0;  // and the latest the operator has the arm back
  Eigen::Vector3d rim_offset_m_ = Eigen::Vector3d::Zero();
  AssistanceView view_;
};

}  // namespace leadtime::server
