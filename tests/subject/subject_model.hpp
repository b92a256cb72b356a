#pragma once

// A synthetic subject in the catching room: it watches what the console
// shows and moves the operator's hand as a person would (thesis §2.4.1,
// §4.1.1, §4.6), by synthetic_operator.hpp's model of a catcher:
//   - holds the input device at home, which reports it there as a haptic
//     device or tracker does whether the hand moves or not, until a new
//     throw's ball flies ("go": the first view of it in flight);
//   - perceives the catch point: the point of the drawn trajectory nearest
//     the can's rim at home, within reach; the arrival is when the
//     trajectory gets there;
//   - after its reaction time takes the control and reaches there
//     (synthesize_reach: first MJ reach off by the perception error, the
//     novice's wrong first direction, corrections ≥ 100 ms apart, tremor,
//     sensor noise); whenever a newer trajectory moves the point by more
//     than a threshold it re-aims: before the reach starts by planning it
//     afresh from the same draws, once moving by one more sub-movement;
//   - once the ball has passed, brings the hand home on an MJ path, holds it
//     there, and waits there for the next throw.
// Pure: no clock, no I/O. The caller hands it views as they arrive and asks
// for a target at each of its own sample times (a monotonic clock, seconds).
// Units: metres, room frame; the targets are for the can's base, as the
// console's arm_target frames are.

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>

#include "server/intent/minimum_jerk.hpp"
#include "tests/subject/synthetic_operator.hpp"

namespace leadtime::intent {

// One sample of a state frame's catching.trajectory: where the drawn ball
// will be t_s later.
struct ViewTrajectoryPoint {
  double t_s = 0.0;
  Eigen::Vector3d centre_m = Eigen::Vector3d::Zero();
};

struct ViewBall {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  bool in_flight = false;
  std::uint32_t throw_number = 0;
};

// What a console shows at one instant: the parts of a state frame a catcher
// acts on.
struct ConsoleView {
  double time_s = 0.0;                 // when it was shown (the subject's clock)
  std::optional<ViewBall> ball;        // catching.ball (τv ahead)
  std::span<const ViewTrajectoryPoint> trajectory;  // catching.trajectory (empty: none)
  std::optional<std::uint32_t> last_throw;          // catching.last_throw.throw_number
  bool assisted = false;  // catching.assisted: system C has the arm (an informed console colours the can)
  // The arm moves on its own (system C has it), coloured or not: the can leaves the hand's path.
  bool arm_autonomous = false;
};

struct SubjectParams {
  Skill skill = Skill::expert;
  std::uint64_t seed = 1;   // one per subject; each throw's reach draws from it and the throw number
  // The hand's model: its reaction-time and first-MJ duration distributions, perception error,
  // corrections. Empty: SyntheticOperatorParams::for_skill(skill). A calibration to the thesis's
  // subjects (Table 4.1, §4.6.1: 249 ± 90 ms) sets it per skill.
  std::optional<SyntheticOperatorParams> hand;
  // Told that system C takes over and shown the can coloured while it does (thesis §4.7,
  // Experiment 4): from the moment the console shows the arm assisted the subject leaves the
  // catch to it and makes no more corrections; an uninformed subject keeps correcting.
  bool informed = false;
  // An uninformed subject whose can has moved on its own (system C took the arm) grows unsure of
  // the system (thesis §4.6.1: under C the inputs' R was "significantly higher", and subjects
  // "complained that system C was difficult to understand and did not behave as they expected"):
  // after each such throw, up to confusion_throws of them, its perception error grows by
  // confusion_perception_gain times its own and its reaction by confusion_reaction_s, each over
  // confusion_throws (so at most by the full gain and delay). An informed subject expects it.
  // The gain is fitted to Table 4.2's C (docs/subjects.md); the reaction and the throws are guesses.
  double confusion_perception_gain = 9.0;
  double confusion_reaction_s = 0.05;
  int confusion_throws = 3;
  double rate_hz = 100.0;   // the targets' sample rate
  // The can at home: its base (the home target) and its rim's centre.
  Eigen::Vector3d home_base_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d home_rim_m = Eigen::Vector3d::UnitZ();
  // The rim from the base while the subject steers the can (the arm faces it along the map's
  // approach-elevation, as the console shows): the subject puts the rim on the ball. Empty: as at home.
  std::optional<Eigen::Vector3d> target_rim_offset_m;
  // How far from the rim at home the subject will reach for the ball.
  double reach_m = 0.6;
  // A practised subject ends the reach this much earlier than it would with its own hand: the
  // arm follows its targets with a lag, which the console's arm (τv ahead) shows.
  double arm_lead_s = 0.12;
  // A newer trajectory that moves the perceived point by more than this
  // brings a re-aiming sub-movement (≥ min_spacing_s after the last).
  double reaim_threshold_m = 0.015;
  double reaim_duration_s = 0.15;
  // After the ball's arrival: hold, then back home over return_s, then hold
  // home for home_hold_s; the throw is then done and the hand waits at home.
  double pass_hold_s = 0.25;
  double return_s = 0.5;
  double home_hold_s = 0.6;
  // Views without a ball in flight for this long end a reach early (the
  // ball vanished: caught, or out of sight).
  double lost_ball_s = 0.3;
};

// Throws leadtime::Error naming the field.
void validate(const SubjectParams& params);

enum class SubjectPhase : std::uint8_t { waiting, reacting, reaching, returning, holding_home };
[[nodiscard]] std::string_view to_string(SubjectPhase phase) noexcept;

struct SubjectTarget {
  Eigen::Vector3d base_m = Eigen::Vector3d::Zero();
  std::uint32_t throw_number = 0;
  SubjectPhase phase = SubjectPhase::reaching;
};

// The throw being caught (for logs and tests).
struct SubjectThrow {
  std::uint32_t throw_number = 0;
  double go_s = 0.0;          // when the ball was first seen flying
  double arrival_s = 0.0;     // when the perceived trajectory reaches the catch point
  double reaction_s = 0.0;    // drawn: the control is taken at go + reaction
  double reach_start_s = 0.0; // the first reach starts
  Eigen::Vector3d catch_point_m = Eigen::Vector3d::Zero();   // perceived at go (rim), within reach
  Eigen::Vector3d aimed_base_m = Eigen::Vector3d::Zero();    // the newest aim (base)
  bool wrong_direction = false;
  std::uint32_t reaims = 0;
  bool arm_moved_on_its_own = false;  // seen during the throw
};

class SubjectModel {
 public:
  explicit SubjectModel(SubjectParams params);  // validates

  // A view as it arrives; views must not go back in time (an older one is ignored).
  void observe(const ConsoleView& view);
  // The target to send at t_s (non-decreasing): every sample, at home while waiting and reacting.
  [[nodiscard]] SubjectTarget target_at(double t_s);

  [[nodiscard]] SubjectPhase phase() const noexcept { return phase_; }
  [[nodiscard]] const std::optional<SubjectThrow>& current_throw() const noexcept { return throw_; }
  [[nodiscard]] std::uint32_t throws_finished() const noexcept { return finished_; }
  // Throws so far in which the subject, uninformed, saw its can move on its own (capped at confusion_throws).
  [[nodiscard]] int surprises() const noexcept { return surprises_; }
  [[nodiscard]] const SyntheticOperatorParams& operator_params() const noexcept { return operator_; }
  [[nodiscard]] const SubjectParams& params() const noexcept { return params_; }

 private:
  // The trajectory's point nearest the rim at home, brought within reach, and when it is there.
  struct Perceived {
    Eigen::Vector3d rim_m;
    double at_s;
  };
  [[nodiscard]] std::optional<Perceived> perceive(const ConsoleView& view) const;
  [[nodiscard]] SyntheticReach plan(double go_s, std::uint32_t number, const Perceived& p) const;
  void begin_throw(const ConsoleView& view, std::uint32_t number, const Perceived& p);
  void reaim(const ConsoleView& view, const Perceived& p);
  // The throw is over for the subject: back to waiting for the next.
  void finish_throw();
  // Throw `number`'s ball seen flying at time_s: its "go", unless seen before.
  void note_go(double time_s, std::uint32_t number);
  [[nodiscard]] Eigen::Vector3d hand_at(double t_s) const;
  [[nodiscard]] SubjectTarget waiting_at_home() const noexcept;

  SubjectParams params_;
  SyntheticOperatorParams operator_;
  Eigen::Vector3d base_from_rim_m_;
  SubjectPhase phase_ = SubjectPhase::waiting;
  std::optional<SubjectThrow> throw_;
  std::uint32_t done_throw_ = 0;     // the newest throw caught for or finished
  std::uint32_t finished_ = 0;       // throws the subject saw through
  int surprises_ = 0;
  std::optional<double> go_seen_s_;  // a throw's ball seen flying, waiting for its trajectory
  std::uint32_t go_throw_ = 0;
  double last_view_s_ = -1e300;
  double last_flying_s_ = 0.0;
  // The reach: its samples from go at rate_hz, and the re-aiming offset (an MJ sum from zero).
  SyntheticReach reach_;
  MinimumJerkSum offset_;
  double last_submovement_s_ = 0.0;
  // The way home.
  MinimumJerk return_;
};

}  // namespace leadtime::intent
