#include "server/experiments/replay.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "server/session/frame_json.hpp"
#include "shared/core/error.hpp"

namespace leadtime::server::experiments {

using nlohmann::json;

namespace {

// Rows of `table` in the range, oldest first, each handed to `take`.
template <typename Take>
void each_row(storage::Database& db, const std::string& sql, const ReplayRange& r, const char* table, Take take) {
  storage::Statement s(db, sql);
  s.bind(1, r.session_id).bind(2, r.from_ns).bind(3, r.to_ns);
  std::size_t n = 0;
  while (s.step()) {
    if (++n > Replay::row_limit) {
      throw Error(std::string("the stretch holds more than ") + std::to_string(Replay::row_limit) + " rows of " + table +
                  ": replay a shorter one");
    }
    take(s);
  }
}

// The newest entry at or before `at` (by its .at), or null.
template <typename T>
const T* newest(const std::vector<T>& v, std::int64_t at) {
  const auto it = std::upper_bound(v.begin(), v.end(), at, [](std::int64_t t, const T& e) { return t < e.at; });
  return it == v.begin() ? nullptr : &*(it - 1);
}

json vec(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

}  // namespace

Replay Replay::load(storage::Database& db, const ReplayRange& range, const models::FunnelParams& funnel,
                    const models::BallFilterParams& ball) {
  Replay r;
  r.range_ = range;
  r.funnel_ = funnel;
  r.ball_params_ = ball;
  each_row(db,
           "SELECT received_at_ns, x_m, y_m, heading_rad, speed_mps, turn_rate_radps FROM odometry "
           "WHERE session_id = ? AND received_at_ns BETWEEN ? AND ? ORDER BY received_at_ns",
           range, "odometry", [&](const storage::Statement& s) {
             r.poses_.push_back({s.column_int(0), s.column_double(1), s.column_double(2), s.column_double(3),
                                 s.column_double(4), s.column_double(5)});
           });
  each_row(db,
           "SELECT issued_at_ns, speed_mps, curvature_per_m, turn_rate_radps, mode FROM commands "
           "WHERE session_id = ? AND issued_at_ns BETWEEN ? AND ? ORDER BY issued_at_ns",
           range, "commands", [&](const storage::Statement& s) {
             r.commands_.push_back({s.column_int(0), s.column_double(1), s.column_double(2), s.column_double(3),
                                    s.column_text(4) == "spin"});
           });
  each_row(db,
           "SELECT received_at_ns, q1_rad, q2_rad, q3_rad, q4_rad, q5_rad, q6_rad, assisted, last_throw_number, "
           "last_verdict, last_closest_m FROM arm_states WHERE session_id = ? AND received_at_ns BETWEEN ? AND ? "
           "ORDER BY received_at_ns",
           range, "arm_states", [&](const storage::Statement& s) {
             Arm a;
             a.at = s.column_int(0);
             for (int i = 0; i < 6; ++i) a.q[i] = s.column_double(1 + i);
             a.assisted = s.column_int(7) != 0;
             a.last_throw = s.column_int(8);
             a.verdict = s.column_text(9);
             a.closest_m = s.column_double(10);
             r.arm_.push_back(std::move(a));
           });
  std::string cov;
  for (int i = 1; i <= 6; ++i) {
    for (int j = i; j <= 6; ++j) cov += ", cov_" + std::to_string(i) + std::to_string(j);
  }
  each_row(db,
           "SELECT received_at_ns, throw_number, valid, in_flight, x_m, y_m, z_m, vx_mps, vy_mps, vz_mps" + cov +
               " FROM ball_estimates WHERE session_id = ? AND received_at_ns BETWEEN ? AND ? ORDER BY received_at_ns",
           range, "ball_estimates", [&](const storage::Statement& s) {
             Ball b;
             b.at = s.column_int(0);
             b.throw_number = s.column_int(1);
             b.estimate.valid = s.column_int(2) != 0;
             b.in_flight = s.column_int(3) != 0;
             b.estimate.state.position_m = {s.column_double(4), s.column_double(5), s.column_double(6)};
             b.estimate.state.velocity_mps = {s.column_double(7), s.column_double(8), s.column_double(9)};
             int k = 10;
             for (Eigen::Index i = 0; i < 6; ++i) {
               for (Eigen::Index j = i; j < 6; ++j) {
                 b.estimate.covariance(i, j) = b.estimate.covariance(j, i) = s.column_double(k++);
               }
             }
             b.estimate.time = std::chrono::nanoseconds(b.at);
             r.balls_.push_back(b);
           });
  return r;
}

std::size_t Replay::rows() const noexcept { return poses_.size() + commands_.size() + arm_.size() + balls_.size(); }

json Replay::frame_at(double t_s, std::uint64_t seq) const {
  const double t = std::clamp(t_s, 0.0, duration_s());
  const std::int64_t at = range_.from_ns + static_cast<std::int64_t>(std::llround(t * 1e9));
  const Pose* p = newest(poses_, at);
  const Command* c = newest(commands_, at);
  json frame = {
      {"type", "state"},
      {"session_id", range_.session_id},
      {"seq", seq},
      {"state_source", "measured"},
      {"robot",
       {{"x_m", p ? p->x : 0.0},
        {"y_m", p ? p->y : 0.0},
        {"heading_rad", p ? p->heading : 0.0},
        {"speed_mps", p ? p->speed : 0.0},
        {"turn_rate_radps", p ? p->turn : 0.0}}},
      {"command",
       {{"speed_mps", c ? c->speed : 0.0},
        {"curvature_per_m", c ? c->curvature : 0.0},
        {"mode", c && c->spin ? "spin" : "arc"},
        {"turn_rate_radps", c ? c->turn : 0.0}}},
      // The link as it was is in the recording; a replay has none of its own.
      {"link", {{"state", "up"}, {"reason", "replay"}}},
      {"replay", {{"position_s", t}, {"duration_s", duration_s()}, {"at_ns", std::to_string(at)}}},
  };
  if (catching()) {
    const Arm* a = newest(arm_, at);
    json last_throw = nullptr;
    if (a != nullptr && a->verdict != "none" && a->last_throw > 0) {
      last_throw = {{"throw_number", a->last_throw}, {"caught", a->verdict == "caught"}, {"closest_m", a->closest_m}};
    }
    json ball = nullptr;
    json trajectory = nullptr;
    const Ball* b = newest(balls_, at);
    // An estimate older than half a second is no longer the ball (as live).
    if (b != nullptr && b->estimate.valid && at - b->at <= 500'000'000) {
      ball = {{"position_m", vec(b->estimate.state.position_m)},
              {"velocity_mps", vec(b->estimate.state.velocity_mps)},
              {"in_flight", b->in_flight},
              {"throw_number", b->throw_number}};
      std::array<models::FunnelSample, 160> samples;
      const std::size_t n = b->in_flight ? models::project_funnel(ball_params_, funnel_, b->estimate, samples) : 0;
      trajectory = funnel_json(std::span(samples).first(n));
    }
    json joints = json::array();
    for (int i = 0; i < 6; ++i) joints.push_back(a ? a->q[i] : 0.0);
    frame["catching"] = {{"arm", {{"joints_rad", joints}, {"assisted", a ? a->assisted : false}}},
                         // The experimenter sees who moved the arm, whatever the subject was told.
                         {"informed", true},
                         {"ball", ball},
                         {"trajectory", trajectory},
                         {"last_throw", last_throw}};
  }
  return frame;
}

}  // namespace leadtime::server::experiments
