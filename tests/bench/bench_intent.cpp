// bench_intent: the operator-intent models on synthetic expert catchers
// (thesis §4.4.2–4.4.3). Per configuration — a haptic device at 1 kHz and
// an XR controller at 90 Hz — N throws: ballistic arcs (shared/models/
// ballistics.hpp, with drag) into the 60×60 cm catching window, each with a
// synthetic expert's reach from a home 0.3 m behind the window's centre
// (one dominant MJ, tremor, sensor noise). Measured:
//   (a) the prediction time gain for reaching within 6 cm of the hand's
//       final position: the time from which the raw hand stays within 6 cm
//       minus the time from which the prediction does (target median ≥ 70 ms);
//   (b) classification 200 ms before impact, each hand's predicted endpoint
//       against its own ball trajectory and against all the others: false
//       positives and false negatives per threshold, and the best threshold
//       (target ≤ 10 % FP and ≤ 20 % FN);
//   (c) the predictor's time per update (target median ≤ 20 µs), and the
//       heap allocations made inside update() (must be 0: it runs in the
//       haptic loop).
//
// Then (d) a simulated study (tests/bench/simulated_study.hpp): 10
// synthetic subjects (3 novice, 4 intermediate, 3 expert) catch the launcher
// pattern's throws under systems A, B and C with 0 and 200 ms each way,
// closed-loop through the real session and the agent's simulated catching
// site (balls flown from the pattern with the launcher's scatter, seen
// without the cameras) on a virtual clock: the catch rate per system and
// delay.
//
//   build/tests/bench_intent [--throws N (1000)] [--seed S (1)] [--study-throws N (9; 0: no study)]
//
// Prints JSON lines: per configuration one "thresholds" line per threshold
// and a "summary" line; then one "study_condition" line per subject, system
// and delay, "study_rate" lines (per system and delay, and per skill too),
// and "study_time".

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "server/intent/endpoint_predictor.hpp"
#include "server/intent/intent_detector.hpp"
#include "tests/subject/synthetic_operator.hpp"
#include "shared/core/error.hpp"
#include "shared/models/ballistics.hpp"
#include "shared/models/catch_point.hpp"
#include "tests/bench/allocation_counter.hpp"  // counts heap allocations: update() makes none
#include "tests/bench/bench_args.hpp"
#include "tests/bench/simulated_study.hpp"
#include "shared/world/world_map.hpp"

namespace {

using namespace leadtime;
using namespace leadtime::intent;

using benchmarks::allocations;
using benchmarks::percentile;

struct Options {
  int throws = 1000;
  std::uint64_t seed = 1;
  int study_throws = 9;
};

Options parse(int argc, char** argv) {
  long long throws = 1000, seed = 1, study_throws = 9;
  benchmarks::parse_flags(argc, argv,
                          "bench_intent [--throws N (1000)] [--seed S (1)] [--study-throws N (9; 0: no study)]: "
                          "operator-intent prediction and detection, and a simulated study of synthetic subjects, "
                          "JSON lines",
                          {{"--throws", &throws, 2}, {"--seed", &seed}, {"--study-throws", &study_throws, 0}});
  return Options{static_cast<int>(throws), static_cast<std::uint64_t>(seed), static_cast<int>(study_throws)};
}

struct Throw {
  std::vector<TimedPoint> ball;  // from go (t = 0) until just past the window
  Eigen::Vector3d catch_point_m;
  double arrival_s;  // the ball at the catch point, after go
};

// A ball through a random point of the window at a random flight time, as
// from the launcher 4.25 m away: the state at the window, propagated back
// to the launch.
Throw make_throw(std::mt19937_64& rng) {
  const models::CatchWindow window;
  const models::BallisticsParams ballistics;
  std::uniform_real_distribution<double> across(-1.0, 1.0), flight(0.66, 0.84);
  Throw t;
  t.catch_point_m = Eigen::Vector3d(window.plane_x_m, window.centre_y_m + window.half_width_m * across(rng),
                                    window.centre_z_m + window.half_height_m * across(rng));
  t.arrival_s = flight(rng);
  const double range_m = 4.25;
  const Eigen::Vector3d muzzle(window.plane_x_m + range_m, 0.0, 1.15);
  // Drag-free aim (close enough: the path is whatever the ballistics make it).
  Eigen::Vector3d v_launch = (t.catch_point_m - muzzle) / t.arrival_s;
  v_launch.z() += 0.5 * 9.81 * t.arrival_s;
  const models::BallState at_launch{muzzle, v_launch};
  // The arc actually flown, re-timed so it is at its window crossing at arrival.
  models::BallState s = at_launch;
  std::vector<TimedPoint> path;
  double crossing_s = -1.0;
  for (double time = 0.0; time < 1.5; time += 0.01) {
    path.push_back(TimedPoint{time, s.position_m});
    const models::BallState next = models::propagate(ballistics, s, 0.01);
    if (crossing_s < 0.0 && next.position_m.x() <= window.plane_x_m) {
      const double f = (s.position_m.x() - window.plane_x_m) / (s.position_m.x() - next.position_m.x());
      crossing_s = time + 0.01 * f;
      t.catch_point_m = s.position_m + f * (next.position_m - s.position_m);
    }
    if (next.position_m.x() < window.plane_x_m - 0.6) break;
    s = next;
  }
  const double shift = t.arrival_s - crossing_s;
  for (TimedPoint& p : path) p.time_s += shift;
  t.ball = std::move(path);
  return t;
}

struct Config {
  const char* name;
  double rate_hz;
  double sensor_noise_m;
  EndpointPredictorParams predictor;  // as the session's operator-intent stage picks it for this input
};

void run(const Config& config, const std::vector<Throw>& throws, std::uint64_t seed) {
  const Eigen::Vector3d home(models::CatchWindow{}.plane_x_m - 0.30, models::CatchWindow{}.centre_y_m,
                             models::CatchWindow{}.centre_z_m);
  SyntheticOperatorParams op = SyntheticOperatorParams::for_skill(Skill::expert);
  op.sensor_noise_m = config.sensor_noise_m;
  EndpointPredictor predictor(config.predictor);

  constexpr double near_m = 0.06;        // thesis Fig. 4.14
  constexpr double classify_at_s = 0.2;  // before impact
  std::vector<double> gain_ms, update_us, moving_update_us, reach_m, own_distance;
  std::vector<Eigen::Vector3d> endpoints(throws.size());
  std::vector<bool> has_endpoint(throws.size(), false);
  std::size_t never_near = 0, refused = 0;
  std::uint64_t update_allocations = 0;
  update_us.reserve(throws.size() * static_cast<std::size_t>(1.3 * config.rate_hz + 2));

  for (std::size_t i = 0; i < throws.size(); ++i) {
    const Throw& th = throws[i];
    ThrowCue cue{home, th.catch_point_m, 0.0, th.arrival_s};
    const SyntheticReach reach = synthesize_reach(op, cue, config.rate_hz, 1.3, seed * 1000003 + i);
    const Eigen::Vector3d final_m = reach.motion.goal_m();
    reach_m.push_back((final_m - home).norm());
    predictor.reset();
    double raw_since = -1.0, pred_since = -1.0;
    bool classified = false;
    for (const HandSample& s : reach.samples) {
      const std::uint64_t allocated = allocations.load(std::memory_order_relaxed);
      const auto t0 = std::chrono::steady_clock::now();
      const EndpointPrediction p = predictor.update(s);
      const auto t1 = std::chrono::steady_clock::now();
      update_allocations += allocations.load(std::memory_order_relaxed) - allocated;
      update_us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
      if (p.phase != MotionPhase::idle) moving_update_us.push_back(update_us.back());
      if (!p.sample_accepted) ++refused;
      const bool raw_near = (s.position_m - final_m).norm() <= near_m;
      const bool pred_near = p.available() && (p.endpoint_m - final_m).norm() <= near_m;
      if (!raw_near)
        raw_since = -1.0;
      else if (raw_since < 0.0)
        raw_since = s.time_s;
      if (!pred_near)
        pred_since = -1.0;
      else if (pred_since < 0.0)
        pred_since = s.time_s;
      if (!classified && s.time_s >= th.arrival_s - classify_at_s) {
        classified = true;
        has_endpoint[i] = p.available();
        endpoints[i] = p.endpoint_m;
      }
    }
    if (raw_since < 0.0 || pred_since < 0.0)
      ++never_near;
    else
      gain_ms.push_back(1000.0 * (raw_since - pred_since));
  }

  // Classification: hand i against ball j, each 200 ms before its own impact.
  const std::vector<double> thresholds = {0.04, 0.05, 0.06, 0.07, 0.08, 0.09, 0.10,
                                          0.11, 0.12, 0.13, 0.14, 0.16, 0.18, 0.20};
  std::vector<std::size_t> fp(thresholds.size(), 0), fn(thresholds.size(), 0);
  const std::size_t n = throws.size();
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < n; ++j) {
      double d = INFINITY;
      if (has_endpoint[i]) {
        const TrajectoryProximity c =
            closest_approach(throws[j].ball, endpoints[i], throws[j].arrival_s - classify_at_s);
        if (c.valid) d = c.distance_m;
      }
      if (i == j) own_distance.push_back(std::isfinite(d) ? d : 9.99);
      for (std::size_t k = 0; k < thresholds.size(); ++k) {
        const bool attempt = d <= thresholds[k];
        if (i == j && !attempt) ++fn[k];
        if (i != j && attempt) ++fp[k];
      }
    }
  }
  std::size_t best = 0;
  double best_cost = INFINITY;
  std::string meeting_targets = "null";  // the smallest threshold with FP ≤ 10 % and FN ≤ 20 %
  for (std::size_t k = 0; k < thresholds.size(); ++k) {
    const double fp_rate = static_cast<double>(fp[k]) / static_cast<double>(n * (n - 1));
    const double fn_rate = static_cast<double>(fn[k]) / static_cast<double>(n);
    std::printf(
        "{\"record\":\"thresholds\",\"config\":\"%s\",\"threshold_m\":%.2f,\"false_positive_rate\":%.4f,"
        "\"false_negative_rate\":%.4f}\n",
        config.name, thresholds[k], fp_rate, fn_rate);
    if (meeting_targets == "null" && fp_rate <= 0.10 && fn_rate <= 0.20) {
      char text[16];
      std::snprintf(text, sizeof text, "%.2f", thresholds[k]);
      meeting_targets = text;
    }
    if (fp_rate + fn_rate < best_cost) {
      best_cost = fp_rate + fn_rate;
      best = k;
    }
  }
  const double best_fp = static_cast<double>(fp[best]) / static_cast<double>(n * (n - 1));
  const double best_fn = static_cast<double>(fn[best]) / static_cast<double>(n);
  std::printf(
      "{\"record\":\"summary\",\"config\":\"%s\",\"rate_hz\":%.0f,\"sensor_noise_m\":%.4f,\"throws\":%zu,"
      "\"reach_median_m\":%.3f,\"gain_median_ms\":%.1f,\"gain_p15_ms\":%.1f,\"gain_p85_ms\":%.1f,"
      "\"gain_target_median_ms\":70,\"never_within_6cm\":%zu,\"own_distance_median_m\":%.4f,"
      "\"best_threshold_m\":%.2f,\"best_false_positive_rate\":%.4f,\"best_false_negative_rate\":%.4f,"
      "\"classification_targets\":{\"false_positive_rate\":0.10,\"false_negative_rate\":0.20},"
      "\"threshold_meeting_targets_m\":%s,\"no_prediction_200ms_before\":%zu,"
      "\"update_median_us\":%.3f,\"update_p99_us\":%.3f,\"moving_update_median_us\":%.3f,\"moving_update_p99_us\":%.3f,"
      "\"update_max_us\":%.1f,\"update_target_median_us\":20,"
      "\"updates\":%zu,\"allocations_in_update\":%llu,\"refused_samples\":%zu}\n",
      config.name, config.rate_hz, config.sensor_noise_m, n, percentile(reach_m, 0.5), percentile(gain_ms, 0.5),
      percentile(gain_ms, 0.15), percentile(gain_ms, 0.85), never_near, percentile(own_distance, 0.5), thresholds[best],
      best_fp, best_fn, meeting_targets.c_str(),
      static_cast<std::size_t>(std::count(has_endpoint.begin(), has_endpoint.end(), false)), percentile(update_us, 0.5),
      percentile(update_us, 0.99), percentile(moving_update_us, 0.5), percentile(moving_update_us, 0.99),
      percentile(update_us, 1.0), update_us.size(), static_cast<unsigned long long>(update_allocations), refused);
  std::fflush(stdout);
}

}  // namespace

const char* skill_name(Skill s) {
  return s == Skill::novice ? "novice" : s == Skill::intermediate ? "intermediate" : "expert";
}

// (d): every subject under every system and delay; the catch rates.
void run_study(int throws, std::uint64_t seed) {
  using benchmarks::StudyCondition;
  using server::AssistSystem;
  const auto started = std::chrono::steady_clock::now();
  const world::WorldMap map = world::load_world_map(std::string(LEADTIME_MAPS_DIR) + "/catching.map");
  const benchmarks::StudyRig rig = benchmarks::study_rig(map, std::string(LEADTIME_PATTERNS_DIR) + "/catching-window.throws",
                                                         std::string(LEADTIME_CALIBRATIONS_DIR) + "/sim_stereo.yml");
  std::vector<benchmarks::StudySubject> subjects;
  const Skill skills[] = {Skill::novice, Skill::novice, Skill::novice, Skill::intermediate, Skill::intermediate,
                          Skill::intermediate, Skill::intermediate, Skill::expert, Skill::expert, Skill::expert};
  for (int i = 0; i < 10; ++i) {
    char code[8];
    std::snprintf(code, sizeof code, "S%02d", i + 1);
    subjects.push_back({code, skills[i], seed * 1000 + static_cast<std::uint64_t>(i) + 1});
  }
  const AssistSystem systems[] = {AssistSystem::A, AssistSystem::B, AssistSystem::C};
  const int delays_ms[] = {0, 200};
  struct Tally {
    int throws = 0, catches = 0;
  };
  // [system][delay] and [skill][system][delay]
  Tally overall[3][2]{};
  Tally by_skill[3][3][2]{};
  std::uint64_t targets = 0;
  for (std::size_t si = 0; si < subjects.size(); ++si) {
    const auto& subject = subjects[si];
    for (int s = 0; s < 3; ++s) {
      for (int d = 0; d < 2; ++d) {
        const StudyCondition condition{systems[s], delays_ms[d]};
        const benchmarks::ConditionResult r =
            benchmarks::run_condition(rig, subject, condition, throws, seed * 100 + si + 1);
        std::printf(
            R"({"type":"study_condition","subject":"%s","skill":"%s","system":"%s","one_way_delay_ms":%d,)"
            R"("virtual_delay_ms":%.1f,"throws":%d,"catches":%d,"no_outcome":%d,"catch_intents":%d,)"
            R"("assist_takeovers":%d,"closest_mean_m":%.4f,"targets":%llu})"
            "\n",
            subject.code.c_str(), skill_name(subject.skill), std::string(server::to_string(systems[s])).c_str(),
            delays_ms[d], r.virtual_delay_ms, r.throws, r.catches, r.no_outcome, r.attempts, r.takeovers,
            r.closest_mean_m, static_cast<unsigned long long>(r.targets));
        std::fflush(stdout);
        overall[s][d].throws += r.throws;
        overall[s][d].catches += r.catches;
        auto& k = by_skill[static_cast<int>(subject.skill)][s][d];
        k.throws += r.throws;
        k.catches += r.catches;
        targets += r.targets;
      }
    }
  }
  const auto rate = [](const Tally& t) { return t.throws > 0 ? static_cast<double>(t.catches) / t.throws : 0.0; };
  for (int s = 0; s < 3; ++s) {
    for (int d = 0; d < 2; ++d) {
      std::printf(R"({"type":"study_rate","skill":"all","system":"%s","one_way_delay_ms":%d,"throws":%d,"catches":%d,"catch_rate":%.3f})"
                  "\n",
                  std::string(server::to_string(systems[s])).c_str(), delays_ms[d], overall[s][d].throws,
                  overall[s][d].catches, rate(overall[s][d]));
      for (const Skill skill : {Skill::novice, Skill::intermediate, Skill::expert}) {
        const Tally& t = by_skill[static_cast<int>(skill)][s][d];
        std::printf(R"({"type":"study_rate","skill":"%s","system":"%s","one_way_delay_ms":%d,"throws":%d,"catches":%d,"catch_rate":%.3f})"
                    "\n",
                    skill_name(skill), std::string(server::to_string(systems[s])).c_str(), delays_ms[d], t.throws,
                    t.catches, rate(t));
      }
    }
  }
  std::printf(R"({"type":"study_time","subjects":10,"throws_per_condition":%d,"targets":%llu,"wall_s":%.1f})"
              "\n",
              throws, static_cast<unsigned long long>(targets),
              std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count());
}

int main(int argc, char** argv) try {
  const Options options = parse(argc, argv);
  std::mt19937_64 rng(options.seed);
  std::vector<Throw> throws;
  for (int i = 0; i < options.throws; ++i) throws.push_back(make_throw(rng));
  // A haptic device: 1 kHz, 0.2 mm noise; an XR controller: 90 Hz, 1.5 mm.
  run(Config{"haptic_1khz", 1000.0, 0.0002, EndpointPredictorParams{}}, throws, options.seed);
  run(Config{"xr_90hz", 90.0, 0.0015, EndpointPredictorParams::for_xr_controller()}, throws, options.seed);
  if (options.study_throws > 0) run_study(options.study_throws, options.seed);
  return 0;
} catch (const leadtime::Error& e) {
  std::fprintf(stderr, "bench_intent: %s\n", e.what());
  return 2;
}
