#include "robot_agent/vision/flight_monitor.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <random>
#include <vector>

#include "tests/support/sim_throws.hpp"

namespace leadtime::vision {
namespace {

using namespace std::chrono_literals;
using vision_test::BallisticThrow;

constexpr auto frame = 20ms;

// Stereo-like noise: mostly along the line of sight (x), growing with the
// square of the range from the cameras at x = −1.6: 2 cm at the launcher,
// four times what the simulated rig measures there (stereo_ball_tracker_test).
Eigen::Vector3d measured(const Eigen::Vector3d& p, std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  const double range = p.x() + 1.6;
  const double depth = 0.02 * (range / 6.25) * (range / 6.25);
  return p + Eigen::Vector3d(depth * n(rng), 0.002 * n(rng), 0.002 * n(rng));
}

struct Recording {
  std::vector<FlightState> states;
  std::vector<std::chrono::nanoseconds> times;
};

Recording run(const BallisticThrow& t, std::chrono::nanoseconds first, std::chrono::nanoseconds last,
              std::uint64_t seed, const FlightParams& params = {}) {
  std::mt19937_64 rng(seed);
  Recording r;
  FlightState s;
  for (auto time = first; time <= last; time += frame) {
    const auto p = t.at(time);
    s = step(params, s, time, p ? std::optional(measured(*p, rng)) : std::nullopt);
    r.states.push_back(s);
    r.times.push_back(time);
  }
  return r;
}

TEST(BallVisionFlight, AThrowIsDeclaredWithinAFewFramesOfItsLaunch) {
  std::mt19937_64 rng(3);
  std::uniform_int_distribution<int> phase_us(0, 19999);
  std::chrono::nanoseconds worst_latency{0}, worst_start_error{0};
  constexpr int throws = 300;
  for (int k = 0; k < throws; ++k) {
    const auto launch = 1s + std::chrono::microseconds(phase_us(rng));  // anywhere between two frames
    const BallisticThrow t = vision_test::random_throw(rng, launch);
    const Recording r = run(t, 0s, launch + 2s, static_cast<std::uint64_t>(k));
    const auto started = std::find_if(r.states.begin(), r.states.end(),
                                      [](const FlightState& s) { return s.event == FlightEvent::throw_started; });
    ASSERT_NE(started, r.states.end()) << "throw " << k;
    const auto at = r.times[static_cast<std::size_t>(started - r.states.begin())];
    EXPECT_EQ(started->throws, 1u);
    worst_latency = std::max(worst_latency, at - launch);
    worst_start_error = std::max(worst_start_error, std::chrono::abs(started->throw_start - launch));
    // Nothing before the launch looked like a throw.
    EXPECT_TRUE(std::none_of(r.states.begin(), started, [](const FlightState& s) { return s.in_flight(); }));
    // And the flight ends once, when the ball passes the arm.
    const auto ended =
        std::find_if(started, r.states.end(), [](const FlightState& s) { return s.event == FlightEvent::throw_ended; });
    ASSERT_NE(ended, r.states.end());
    EXPECT_EQ(ended->last_end, FlightEnd::passed_arm);
    EXPECT_LT(t.at(r.times[static_cast<std::size_t>(ended - r.states.begin())])->x(), 0.01);  // measured, noisy
    EXPECT_EQ(r.states.back().throws, 1u);
  }
  std::printf(
      "[ figures ] throw start over %d throws: declared at most %.0f ms after launch, start time off by at "
      "most %.1f ms\n",
      throws, std::chrono::duration<double, std::milli>(worst_latency).count(),
      std::chrono::duration<double, std::milli>(worst_start_error).count());
  EXPECT_LE(worst_latency, 4 * frame);
  EXPECT_LE(worst_start_error, 15ms);
}

TEST(BallVisionFlight, ABallRestingInTheLauncherIsNeverAThrow) {
  // Four times the scatter the rig gives at the launcher, for ten minutes.
  std::mt19937_64 rng(4);
  std::normal_distribution<double> n(0.0, 0.02);
  FlightState s;
  for (auto t = 0ns; t < 600s; t += frame) {
    s = step({}, s, t, vision_test::launcher_mouth_m + Eigen::Vector3d(n(rng), 0.1 * n(rng), 0.1 * n(rng)));
    ASSERT_FALSE(s.in_flight()) << "at " << std::chrono::duration<double>(t).count() << " s";
  }
  EXPECT_EQ(s.throws, 0u);
}

TEST(BallVisionFlight, AFlightEndsWhenTheBallIsLostOrComesToRest) {
  const BallisticThrow t = BallisticThrow::into({0.4, 0.1, 1.2}, 0.8, 500ms);
  FlightParams p;
  FlightState s;
  auto time = 0ns;
  for (; time < 1s; time += frame) s = step(p, s, time, t.at(time));
  ASSERT_TRUE(s.in_flight());
  // Hidden (behind the arm, say): still in flight for 100 ms, then lost.
  s = step(p, s, time, std::nullopt);
  s = step(p, s, time += 80ms, std::nullopt);  // 100 ms since the last fix
  EXPECT_TRUE(s.in_flight());
  s = step(p, s, time += 40ms, std::nullopt);
  EXPECT_FALSE(s.in_flight());
  EXPECT_EQ(s.event, FlightEvent::throw_ended);
  EXPECT_EQ(s.last_end, FlightEnd::lost);

  // Caught in mid-air: the ball stops in the can and the flight ends at rest.
  s = FlightState{};
  for (time = 0ns; time < 1200ms; time += frame) s = step(p, s, time, t.at(time));
  ASSERT_TRUE(s.in_flight());
  const Eigen::Vector3d can = *t.at(time);
  int frames_to_rest = 0;
  while (s.in_flight() && frames_to_rest < 50) {
    s = step(p, s, time += frame, can);
    ++frames_to_rest;
  }
  EXPECT_EQ(s.last_end, FlightEnd::at_rest);
  EXPECT_LE(frames_to_rest, p.rest_frames + p.span_fixes);
}

TEST(BallVisionFlight, AWildFixIsIgnoredNotFollowed) {
  const BallisticThrow t = BallisticThrow::into({0.4, 0.0, 1.2}, 0.8, 200ms);
  FlightState s;
  auto time = 0ns;
  for (; time < 600ms; time += frame) s = step({}, s, time, t.at(time));
  ASSERT_TRUE(s.in_flight());
  s = step({}, s, time, *t.at(time) + Eigen::Vector3d(0.0, 3.0, 0.0));  // a blob 3 m off: 150 m/s
  EXPECT_EQ(s.outliers, 1u);
  EXPECT_TRUE(s.in_flight());
  for (time += frame; time < 800ms; time += frame) s = step({}, s, time, t.at(time));
  EXPECT_TRUE(s.in_flight());
  EXPECT_EQ(s.throws, 1u);
}

TEST(BallVisionFlight, TheArmMovingACaughtBallIsNotAThrow) {
  FlightState s;
  // Swinging the ball through the catching window at 3 m/s, back and forth.
  for (auto t = 0ns; t < 10s; t += frame) {
    const double phase = std::chrono::duration<double>(t).count() * 3.0 / 0.6;
    s = step({}, s, t, Eigen::Vector3d(0.4, 0.3 * std::sin(phase), 1.2));
  }
  EXPECT_EQ(s.throws, 0u);
}

TEST(BallVisionFlight, ABallFirstSeenInFlightStartsAThrowWhenFirstSeen) {
  const BallisticThrow t = BallisticThrow::into({0.4, 0.0, 1.2}, 0.9, 0ms);
  FlightState s;
  const auto first_seen = 200ms;  // at x ≈ 3.7 m
  for (auto time = first_seen; time < 400ms; time += frame) s = step({}, s, time, t.at(time));
  ASSERT_TRUE(s.in_flight());
  EXPECT_LE(std::chrono::abs(s.throw_start - first_seen), 5ms);
}

TEST(BallVisionFlight, StaleOrNonFiniteFixesChangeNothing) {
  FlightState s = step({}, {}, 1s, Eigen::Vector3d(4.65, 0, 1.15));
  const FlightState before = s;
  s = step({}, s, 1s, Eigen::Vector3d(4.0, 0, 1.15));     // same time again
  s = step({}, s, 900ms, Eigen::Vector3d(4.0, 0, 1.15));  // older
  s = step({}, s, 1020ms, Eigen::Vector3d(std::nan(""), 0, 1.15));
  EXPECT_EQ(s.history_count, before.history_count);
  EXPECT_TRUE(s.latest()->room_p_m.isApprox(before.latest()->room_p_m));
}

}  // namespace
}  // namespace leadtime::vision
