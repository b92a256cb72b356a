#include "robot_agent/vision/flight_monitor.hpp"

#include <algorithm>
#include <chrono>

namespace leadtime::vision {
namespace {

double seconds(std::chrono::nanoseconds d) noexcept {
  return std::chrono::duration<double>(d).count();
}

void end_flight(FlightState& s, FlightEnd why) noexcept {
  s.phase = FlightPhase::waiting;
  s.event = FlightEvent::throw_ended;
  s.last_end = why;
  s.fast_spans = 0;
  s.slow_spans = 0;
  s.resting.reset();
}

void forget_history(FlightState& s) noexcept {
  s.history_count = 0;
  s.fast_spans = 0;
  s.slow_spans = 0;
  s.resting.reset();
}

void push(FlightState& s, const TimedFix& f) noexcept {
  if (s.history_count == FlightState::history_limit) {
    std::rotate(s.history.begin(), s.history.begin() + 1, s.history.end());
    s.history_count -= 1;
  }
  s.history[s.history_count++] = f;
}

// Where the straight line through the moving fixes (least squares, position
// against time) comes closest to where the ball rested: the mean of the
// fixes up to the last one still within `still_radius_m` of the anchor.
std::chrono::nanoseconds launch_time(const FlightParams& params, const FlightState& s) noexcept {
  const TimedFix& anchor = *s.resting;
  std::size_t first_moving = s.history_count;
  for (std::size_t i = 0; i < s.history_count; ++i) {
    const TimedFix& f = s.history[i];
    if (f.time > anchor.time && (f.room_p_m - anchor.room_p_m).norm() > params.still_radius_m) {
      first_moving = i;
      break;
    }
  }
  const std::size_t moving = s.history_count - first_moving;
  if (first_moving == 0 || moving < 2) return anchor.time;
  Eigen::Vector3d rest_p = Eigen::Vector3d::Zero(), mean_p = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < first_moving; ++i) rest_p += s.history[i].room_p_m;
  rest_p /= static_cast<double>(first_moving);
  const std::chrono::nanoseconds t0 = s.history[first_moving].time;
  double mean_t = 0.0;
  for (std::size_t i = first_moving; i < s.history_count; ++i) {
    mean_p += s.history[i].room_p_m;
    mean_t += seconds(s.history[i].time - t0);
  }
  mean_p /= static_cast<double>(moving);
  mean_t /= static_cast<double>(moving);
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  double var_t = 0.0;
  for (std::size_t i = first_moving; i < s.history_count; ++i) {
    const double dt = seconds(s.history[i].time - t0) - mean_t;
    v += dt * (s.history[i].room_p_m - mean_p);
    var_t += dt * dt;
  }
  const std::chrono::nanoseconds last_resting = s.history[first_moving - 1].time;
  if (!(var_t > 0.0)) return last_resting;
  v /= var_t;
  if (!(v.squaredNorm() > 0.0)) return last_resting;
  const double at_s = mean_t + (rest_p - mean_p).dot(v) / v.squaredNorm();
  const auto at = t0 + std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(at_s));
  return std::clamp(at, last_resting, t0);
}

}  // namespace

FlightState step(const FlightParams& params, const FlightState& state, std::chrono::nanoseconds time,
                 const std::optional<Eigen::Vector3d>& fix) noexcept {
  FlightState s = state;
  s.event = FlightEvent::none;
  const TimedFix* latest = s.latest();

  // Unseen for too long: the flight (if any) is over and old fixes say nothing.
  if (latest != nullptr && time - latest->time > params.lost_after) {
    if (s.in_flight()) end_flight(s, FlightEnd::lost);
    forget_history(s);
    latest = nullptr;
  }
  if (!fix || !fix->allFinite()) return s;

  if (latest != nullptr) {
    const double dt = seconds(time - latest->time);
    if (!(dt > 0.0)) return s;  // not newer than what we have
    if ((*fix - latest->room_p_m).norm() / dt > params.max_speed_mps) {
      s.outliers += 1;
      return s;
    }
  }
  push(s, {time, *fix});

  const auto span = static_cast<std::size_t>(std::max(2, params.span_fixes));
  if (s.history_count < span) return s;
  const TimedFix& first = s.history[s.history_count - span];
  const TimedFix& last = s.history[s.history_count - 1];
  const double span_s = seconds(last.time - first.time);
  if (!(span_s > 0.0)) return s;
  const double speed = (last.room_p_m - first.room_p_m).norm() / span_s;

  if (s.in_flight()) {
    if (last.room_p_m.x() < params.pass_x_m) {
      end_flight(s, FlightEnd::passed_arm);
      return s;
    }
    s.slow_spans = speed < params.rest_speed_mps ? s.slow_spans + 1 : 0;
    if (s.slow_spans >= params.rest_frames) end_flight(s, FlightEnd::at_rest);
    return s;
  }

  if (speed < params.launch_speed_mps) {
    s.fast_spans = 0;
    s.resting.reset();
    return s;
  }
  // The first fast span starts from where the ball still rested (or from
  // where it was first seen, already flying).
  if (s.fast_spans == 0) s.resting = first;
  s.fast_spans += 1;
  if (s.fast_spans < params.launch_frames || s.resting->room_p_m.x() < params.launch_zone_min_x_m ||
      (last.room_p_m - s.resting->room_p_m).norm() < params.launch_travel_m) {
    return s;
  }
  s.throw_start = launch_time(params, s);
  s.phase = FlightPhase::in_flight;
  s.event = FlightEvent::throw_started;
  s.last_end = FlightEnd::none;
  s.throws += 1;
  s.slow_spans = 0;
  return s;
}

}  // namespace leadtime::vision
