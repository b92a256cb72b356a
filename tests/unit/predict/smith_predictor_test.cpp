#include "server/predict/smith_predictor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <deque>
#include <numbers>
#include <random>
#include <vector>

namespace leadtime::predict {
namespace {

using namespace std::chrono_literals;
using std::chrono::nanoseconds;

// A closed loop on virtual time, 1 ms a tick: the operator's commands go to
// the predictor and, τv later, to a "true" robot (stepped at the agent's
// 200 Hz control rate, with its own parameters); its odometry (with optional
// drift) and laser fixes (with noise) come back after their delays.
struct Scenario {
  nanoseconds virtual_delay = 150ms;
  nanoseconds odometry_delay = 75ms;
  nanoseconds laser_delay = 225ms;     // 150 ms processing + the link
  nanoseconds duration = 30s;
  drive::Params sim_robot;
  drive::Params true_robot;
  double odometry_scale = 1.0;         // distance the odometry reports per metre driven
  double odometry_heading_drift = 0.0; // [rad/s] gyro-free odometry drifts in heading
  bool laser = false;
  double laser_noise_m = 0.01;
  double true_initial_heading = 0.0;   // the robot is not where the model starts it

  struct Result {
    double rms_corrected_m = 0;
    double max_corrected_m = 0;
    double rms_delayed_m = 0;   // the newest measurement as received, shown as is
    double rms_sim_only_m = 0;  // the uncorrected simulation
  };

  Result run() const {
    PredictorParams params;
    params.robot = sim_robot;
    SmithPredictor predictor(params);
    predictor.reset(0s, virtual_delay, drive::State{});

    drive::State truth;
    truth.heading_rad = true_initial_heading;
    drive::State odometry;  // the robot's own dead reckoning, started where the robot is
    odometry.heading_rad = true_initial_heading;
    drive::Command robot_command;
    struct Pending {
      nanoseconds at;
      drive::Command command;
    };
    std::deque<Pending> to_robot;
    struct Measurement {
      nanoseconds arrive, measured;
      drive::State state;
    };
    std::deque<Measurement> odometry_link, laser_link;
    std::mt19937 rng(5);
    std::normal_distribution<double> laser_noise(0.0, laser_noise_m);

    std::vector<drive::State> truth_by_ms;
    std::vector<Pose2> predicted_for_ms, sim_for_ms, delayed_for_ms;
    const auto ticks = duration / 1ms;
    truth_by_ms.resize(static_cast<std::size_t>(ticks + virtual_delay / 1ms + 2));
    predicted_for_ms.resize(truth_by_ms.size());
    sim_for_ms.resize(truth_by_ms.size());
    delayed_for_ms.resize(truth_by_ms.size());
    drive::State newest_received;

    for (long ms = 0; ms <= ticks + virtual_delay / 1ms; ++ms) {
      const nanoseconds now = ms * 1ms;
      const double t = std::chrono::duration<double>(now).count();
      if (ms <= ticks && ms % 50 == 0) {  // 20 Hz commands: a slalom
        const drive::Command c{1.2, 1.2 * std::sin(2.0 * std::numbers::pi * t / 4.0)};
        EXPECT_TRUE(predictor.on_command(now + virtual_delay, c));
        to_robot.push_back({now + virtual_delay, c});
      }
      // The robot: 200 Hz control, commands executed at their time.
      while (!to_robot.empty() && to_robot.front().at <= now) {
        robot_command = to_robot.front().command;
        to_robot.pop_front();
      }
      if (ms % 5 == 0 && ms > 0) {
        const drive::State before = truth;
        truth = drive::step(true_robot, truth, robot_command, 5ms);
        // Odometry integrates what the wheels say: scaled distance, drifting heading.
        const double dx = truth.x_m - before.x_m, dy = truth.y_m - before.y_m;
        const double along = std::hypot(dx, dy) * odometry_scale * (truth.speed_mps >= 0 ? 1 : -1);
        const double turn = drive::wrap_angle(truth.heading_rad - before.heading_rad) + odometry_heading_drift * 0.005;
        odometry.x_m += along * std::cos(odometry.heading_rad + 0.5 * turn);
        odometry.y_m += along * std::sin(odometry.heading_rad + 0.5 * turn);
        odometry.heading_rad = drive::wrap_angle(odometry.heading_rad + turn);
        odometry.speed_mps = truth.speed_mps;
        odometry.turn_rate_radps = truth.turn_rate_radps;
      }
      truth_by_ms[static_cast<std::size_t>(ms)] = truth;
      if (ms % 50 == 25) odometry_link.push_back({now + odometry_delay, now, odometry});
      if (laser && ms % 200 == 100) {
        drive::State fix = truth;
        fix.x_m += laser_noise(rng);
        fix.y_m += laser_noise(rng);
        laser_link.push_back({now + laser_delay, now, fix});
      }
      while (!odometry_link.empty() && odometry_link.front().arrive <= now) {
        EXPECT_TRUE(predictor.on_odometry(odometry_link.front().measured, odometry_link.front().state));
        newest_received = odometry_link.front().state;
        odometry_link.pop_front();
      }
      while (!laser_link.empty() && laser_link.front().arrive <= now) {
        const auto& l = laser_link.front();
        EXPECT_TRUE(predictor.on_laser(l.measured, Pose2{l.state.x_m, l.state.y_m, l.state.heading_rad}));
        laser_link.pop_front();
      }
      predictor.advance(now);
      const Prediction p = predictor.prediction();
      const auto target = static_cast<std::size_t>((p.time / 1ms));
      if (target < predicted_for_ms.size()) {
        predicted_for_ms[target] = Pose2{p.corrected.x_m, p.corrected.y_m, p.corrected.heading_rad};
        sim_for_ms[target] = Pose2{p.simulated.x_m, p.simulated.y_m, p.simulated.heading_rad};
        delayed_for_ms[target] = Pose2{newest_received.x_m, newest_received.y_m, newest_received.heading_rad};
      }
    }

    // Compare after a 2 s settling time, where both the prediction and the truth exist.
    Result r;
    double sc = 0, sd = 0, ss = 0;
    std::size_t n = 0;
    for (long ms = 2000; ms <= ticks; ++ms) {
      const auto i = static_cast<std::size_t>(ms);
      const auto err = [&](const Pose2& p) { return std::hypot(p.x_m - truth_by_ms[i].x_m, p.y_m - truth_by_ms[i].y_m); };
      const double ec = err(predicted_for_ms[i]);
      sc += ec * ec;
      sd += err(delayed_for_ms[i]) * err(delayed_for_ms[i]);
      ss += err(sim_for_ms[i]) * err(sim_for_ms[i]);
      r.max_corrected_m = std::max(r.max_corrected_m, ec);
      ++n;
    }
    r.rms_corrected_m = std::sqrt(sc / static_cast<double>(n));
    r.rms_delayed_m = std::sqrt(sd / static_cast<double>(n));
    r.rms_sim_only_m = std::sqrt(ss / static_cast<double>(n));
    std::printf("[ figures  ] rms corrected %.4f m (max %.4f), delayed %.4f m, simulation alone %.4f m\n",
                r.rms_corrected_m, r.max_corrected_m, r.rms_delayed_m, r.rms_sim_only_m);
    return r;
  }
};

TEST(SmithPredictor, WithAnExactModelThePredictionIsTheRobotVirtualDelayAhead) {
  Scenario s;
  const auto r = s.run();
  RecordProperty("rms_corrected_m", std::to_string(r.rms_corrected_m));
  // Only the 1 ms simulation grid against the robot's 5 ms control steps differs.
  EXPECT_LT(r.rms_corrected_m, 0.005);
  // Showing the delayed measurement is off by v·(τv + τm) ≈ 1.2 m/s × 0.225 s.
  EXPECT_GT(r.rms_delayed_m, 0.2);
}

TEST(SmithPredictor, CorrectsAModelThatIsWrongAndAStartThatIsElsewhere) {
  Scenario s;
  s.true_robot.max_accel_mps2 = 0.7;       // the real robot is more sluggish
  s.true_robot.max_turn_accel_radps2 = 2.0;
  s.true_initial_heading = 0.2;            // and faces another way
  const auto r = s.run();
  // The model alone drifts off by metres; the correction keeps it within centimetres.
  EXPECT_GT(r.rms_sim_only_m, 1.0);
  EXPECT_LT(r.rms_corrected_m, 0.03) << "max " << r.max_corrected_m;
  EXPECT_LT(r.rms_corrected_m, 0.1 * r.rms_delayed_m);
}

TEST(SmithPredictor, LaserFixesHoldDriftingOdometryToTheTruth) {
  Scenario s;
  s.duration = 60s;
  s.odometry_scale = 1.03;
  s.odometry_heading_drift = 0.01;
  const auto without_laser = s.run();
  s.laser = true;
  const auto with_laser = s.run();
  // Odometry alone is followed faithfully, drift and all.
  EXPECT_GT(without_laser.rms_corrected_m, 0.5);
  EXPECT_LT(with_laser.rms_corrected_m, 0.08) << "max " << with_laser.max_corrected_m;
}

TEST(SmithPredictor, MeasurementsOutsideTheHistoryAreRefused) {
  SmithPredictor p(PredictorParams{});
  p.reset(10s, 100ms, drive::State{});
  p.advance(11s);
  EXPECT_FALSE(p.on_odometry(9s, drive::State{}));         // before the start
  EXPECT_TRUE(p.on_odometry(10s + 50ms, drive::State{}));  // before τv has passed: at rest
  EXPECT_FALSE(p.on_odometry(12s, drive::State{}));        // not simulated yet
  EXPECT_TRUE(p.on_odometry(10s + 500ms, drive::State{}));
  EXPECT_TRUE(p.on_laser(10s + 300ms, Pose2{}));           // between two odometry samples
  EXPECT_FALSE(p.on_laser(10s + 700ms, Pose2{}));          // after the newest odometry
  EXPECT_TRUE(p.on_command(10s, drive::Command{1.0, 0.0}));   // already simulated past: runs from now on
  EXPECT_EQ(p.prediction().time, 11s + 100ms);
}

TEST(SmithPredictor, HistoryIsBoundedAndOldInstantsForgotten) {
  SmithPredictor p(PredictorParams{});
  p.reset(0s, 100ms, drive::State{});
  p.advance(20s);  // 20,000 steps of 1 ms into 8192 slots
  EXPECT_FALSE(p.simulated_at(5s).has_value());
  EXPECT_TRUE(p.simulated_at(19s).has_value());
}

}  // namespace
}  // namespace leadtime::predict
