#include "tests/subject/subject_model.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "shared/core/error.hpp"
#include "shared/core/splitmix.hpp"

namespace leadtime::intent {

namespace {

// A flight longer than this is no indoor throw's (thesis ch. 1: at most about a second).
constexpr double max_flight_s = 3.0;
// Sub-movements come at least this far apart (Milner).
constexpr double min_spacing_s = 0.1;

void require(bool ok, const char* field, const std::string& why) {
  if (!ok) throw Error(std::string("synthetic subject: ") + field + " " + why);
}

// Each throw's reach draws from its own stream: the subject's seed and the throw's number.
// Seeds G·n apart (G, SplitMix64's golden-ratio increment, which it adds once more): the same streams as ever.
std::uint64_t throw_seed(std::uint64_t seed, std::uint32_t throw_number) noexcept {
  return splitmix64(seed + 0x9E3779B97F4A7C15ULL * static_cast<std::uint64_t>(throw_number));
}

bool finite_view(const ConsoleView& v) noexcept {
  if (!std::isfinite(v.time_s)) return false;
  if (v.ball && !v.ball->position_m.allFinite()) return false;
  return std::all_of(v.trajectory.begin(), v.trajectory.end(),
                     [](const ViewTrajectoryPoint& p) { return std::isfinite(p.t_s) && p.centre_m.allFinite(); });
}

}  // namespace

void validate(const SubjectParams& p) {
  require(p.rate_hz >= 1.0 && p.rate_hz <= 1000.0, "rate_hz", "must be in [1, 1000]");
  require(p.home_base_m.allFinite() && p.home_rim_m.allFinite(), "home_base_m/home_rim_m", "must be finite");
  require(!p.target_rim_offset_m || p.target_rim_offset_m->allFinite(), "target_rim_offset_m", "must be finite");
  require(p.reach_m > 0.0, "reach_m", "must be > 0");
  require(p.arm_lead_s >= 0.0 && p.arm_lead_s <= 1.0, "arm_lead_s", "must be in [0, 1]");
  require(p.reaim_threshold_m > 0.0, "reaim_threshold_m", "must be > 0");
  require(p.confusion_perception_gain >= 0.0 && p.confusion_perception_gain <= 20.0, "confusion_perception_gain",
          "must be in [0, 20]");
  require(p.confusion_reaction_s >= 0.0 && p.confusion_reaction_s <= 0.5, "confusion_reaction_s",
          "must be in [0, 0.5] s");
  require(p.confusion_throws >= 1 && p.confusion_throws <= 100, "confusion_throws", "must be in [1, 100]");
  require(p.reaim_duration_s > 0.0, "reaim_duration_s", "must be > 0");
  require(p.pass_hold_s >= 0.0 && p.home_hold_s >= 0.0, "pass_hold_s/home_hold_s", "must be ≥ 0");
  require(p.return_s > 0.0, "return_s", "must be > 0");
  require(p.lost_ball_s > 0.0, "lost_ball_s", "must be > 0");
}

std::string_view to_string(SubjectPhase phase) noexcept {
  switch (phase) {
    case SubjectPhase::waiting: return "waiting";
    case SubjectPhase::reacting: return "reacting";
    case SubjectPhase::reaching: return "reaching";
    case SubjectPhase::returning: return "returning";
    case SubjectPhase::holding_home: return "holding_home";
  }
  return "waiting";
}

SubjectModel::SubjectModel(SubjectParams params)
    : params_(params), operator_(params.hand.value_or(SyntheticOperatorParams::for_skill(params.skill))) {
  validate(params_);
  operator_.end_before_arrival_mean_s += params_.arm_lead_s;
  validate(operator_);
  base_from_rim_m_ = -params_.target_rim_offset_m.value_or(params_.home_rim_m - params_.home_base_m);
}

std::optional<SubjectModel::Perceived> SubjectModel::perceive(const ConsoleView& view) const {
  if (view.trajectory.empty()) return std::nullopt;
  const ViewTrajectoryPoint* nearest = nullptr;
  double best = 0.0;
  for (const auto& p : view.trajectory) {
    const double d = (p.centre_m - params_.home_rim_m).squaredNorm();
    if (nearest == nullptr || d < best) {
      nearest = &p;
      best = d;
    }
  }
  Eigen::Vector3d offset = nearest->centre_m - params_.home_rim_m;
  if (offset.norm() > params_.reach_m) offset *= params_.reach_m / offset.norm();
  return Perceived{params_.home_rim_m + offset, view.time_s + std::clamp(nearest->t_s, 0.0, max_flight_s)};
}

SyntheticReach SubjectModel::plan(double go_s, std::uint32_t number, const Perceived& p) const {
  SyntheticOperatorParams hand = operator_;
  const double unsure = params_.confusion_throws > 0
                            ? static_cast<double>(surprises_) / static_cast<double>(params_.confusion_throws)
                            : 0.0;
  hand.perception_sigma_m *= 1.0 + params_.confusion_perception_gain * unsure;
  hand.reaction_mean_s += params_.confusion_reaction_s * unsure;
  ThrowCue cue;
  cue.hand_start_m = params_.home_base_m;
  cue.catch_point_m = p.rim_m + base_from_rim_m_;
  cue.go_s = go_s;
  cue.arrival_s = std::max(p.at_s - go_s, 1e-3);
  const double recording_s = std::min(cue.arrival_s + params_.pass_hold_s + 0.1, 60.0);
  return synthesize_reach(hand, cue, params_.rate_hz, recording_s, throw_seed(params_.seed, number));
}

void SubjectModel::begin_throw(const ConsoleView& view, std::uint32_t number, const Perceived& p) {
  const double go_s = go_seen_s_.value_or(view.time_s);
  reach_ = plan(go_s, number, p);
  offset_.clear(Eigen::Vector3d::Zero());
  SubjectThrow t;
  t.throw_number = number;
  t.go_s = go_s;
  t.arrival_s = p.at_s;
  t.reaction_s = reach_.reaction_s;
  t.reach_start_s = reach_.start_s;
  t.catch_point_m = p.rim_m;
  t.aimed_base_m = p.rim_m + base_from_rim_m_;
  t.wrong_direction = reach_.wrong_direction;
  throw_ = t;
  last_submovement_s_ = go_s + reach_.reaction_s - min_spacing_s;
  last_flying_s_ = view.time_s;
  phase_ = SubjectPhase::reacting;
}

void SubjectModel::reaim(const ConsoleView& view, const Perceived& p) {
  SubjectThrow& t = *throw_;
  const Eigen::Vector3d aim = p.rim_m + base_from_rim_m_;
  const double now = view.time_s;
  if (now >= t.arrival_s - min_spacing_s || (aim - t.aimed_base_m).norm() <= params_.reaim_threshold_m) return;
  // Not moving yet: the reach is planned afresh for the newer point, from the same draws (the
  // same reaction, perception error and timing), unless it would have had to start already.
  if (now < t.reach_start_s) {
    SyntheticReach again = plan(t.go_s, t.throw_number, p);
    if (again.start_s > now) {
      reach_ = std::move(again);
      t.arrival_s = p.at_s;
      t.reach_start_s = reach_.start_s;
      t.aimed_base_m = aim;
      t.wrong_direction = reach_.wrong_direction;
      ++t.reaims;
      return;
    }
  }
  // Moving: a corrective sub-movement superposed on the reach (Flash–Henis), ≥ 100 ms after the last.
  if (now < t.reach_start_s || now < last_submovement_s_ + min_spacing_s) return;
  const Eigen::Vector3d first_aim = t.aimed_base_m - offset_.goal_m();
  if (!offset_.retarget(aim - first_aim, now, params_.reaim_duration_s)) return;
  t.aimed_base_m = aim;
  t.arrival_s = p.at_s;
  ++t.reaims;
  last_submovement_s_ = now;
}

void SubjectModel::observe(const ConsoleView& view) {
  if (view.time_s < last_view_s_ || !finite_view(view)) return;
  last_view_s_ = view.time_s;
  const bool flying = view.ball && view.ball->in_flight;
  switch (phase_) {
    case SubjectPhase::waiting: {
      if (!flying || view.ball->throw_number <= done_throw_) return;
      const std::uint32_t number = view.ball->throw_number;
      note_go(view.time_s, number);
      if (const auto p = perceive(view)) begin_throw(view, number, *p);
      return;
    }
    case SubjectPhase::reacting:
    case SubjectPhase::reaching: {
      const std::uint32_t number = throw_->throw_number;
      if (flying && view.ball->throw_number == number) {
        last_flying_s_ = view.time_s;
        throw_->arm_moved_on_its_own = throw_->arm_moved_on_its_own || view.arm_autonomous;
        const bool left_to_system = params_.informed && view.assisted;
        if (const auto p = perceive(view); p && !left_to_system) reaim(view, *p);
      }
      // The throw is over before its time: its outcome is in, or its ball is gone.
      if ((view.last_throw && *view.last_throw >= number) || view.time_s - last_flying_s_ > params_.lost_ball_s) {
        throw_->arrival_s = std::min(throw_->arrival_s, view.time_s - params_.pass_hold_s);
      }
      return;
    }
    case SubjectPhase::returning:
    case SubjectPhase::holding_home: {
      // The next throw launched while the hand comes home or waits there: "go" is when it was seen,
      // and a hand already home takes it at once.
      if (!flying || view.ball->throw_number <= throw_->throw_number) return;
      const std::uint32_t number = view.ball->throw_number;
      note_go(view.time_s, number);
      if (phase_ == SubjectPhase::holding_home) {
        finish_throw();
        if (const auto p = perceive(view)) begin_throw(view, number, *p);
      }
      return;
    }
  }
}

void SubjectModel::note_go(double time_s, std::uint32_t number) {
  if (!go_seen_s_ || go_throw_ != number) {
    go_seen_s_ = time_s;  // "go": the throw's ball first seen flying
    go_throw_ = number;
  }
}

void SubjectModel::finish_throw() {
  phase_ = SubjectPhase::waiting;
  done_throw_ = std::max(done_throw_, throw_->throw_number);
  ++finished_;
  if (throw_->arm_moved_on_its_own && !params_.informed)
    surprises_ = std::min(surprises_ + 1, params_.confusion_throws);
}

Eigen::Vector3d SubjectModel::hand_at(double t_s) const {
  const auto& samples = reach_.samples;
  const double k = std::round((t_s - throw_->go_s) * params_.rate_hz);
  const auto i = static_cast<std::size_t>(std::clamp(k, 0.0, static_cast<double>(samples.size() - 1)));
  return samples[i].position_m + offset_.evaluate(t_s).position_m;
}

SubjectTarget SubjectModel::target_at(double t_s) {
  if (!throw_) return waiting_at_home();
  const std::uint32_t number = throw_->throw_number;
  if (phase_ == SubjectPhase::reacting) {
    if (t_s < throw_->go_s + throw_->reaction_s) return SubjectTarget{hand_at(t_s), number, phase_};  // still at home
    phase_ = SubjectPhase::reaching;
  }
  if (phase_ == SubjectPhase::reaching) {
    // The ball has passed: home from where the hand is.
    const double end_s = std::min(throw_->arrival_s + params_.pass_hold_s, throw_->go_s + max_flight_s);
    if (t_s < end_s) return SubjectTarget{hand_at(t_s), number, phase_};
    return_ = MinimumJerk{hand_at(t_s), params_.home_base_m, t_s, params_.return_s};
    phase_ = SubjectPhase::returning;
  }
  if (phase_ == SubjectPhase::returning) {
    if (t_s < return_.end_s()) return SubjectTarget{evaluate(return_, t_s).position_m, number, phase_};
    phase_ = SubjectPhase::holding_home;
  }
  if (phase_ == SubjectPhase::holding_home) {
    if (t_s < return_.end_s() + params_.home_hold_s) return SubjectTarget{params_.home_base_m, number, phase_};
    finish_throw();
    // A throw seen launching while the hand came home is still to be caught: keep its "go".
    if (go_seen_s_ && go_throw_ <= done_throw_) go_seen_s_.reset();
  }
  return waiting_at_home();
}

SubjectTarget SubjectModel::waiting_at_home() const noexcept {
  // Between throws the hand holds the input device at home, and the device reports it there.
  return SubjectTarget{params_.home_base_m, done_throw_, SubjectPhase::waiting};
}

}  // namespace leadtime::intent
