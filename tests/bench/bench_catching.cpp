// bench_catching: automatic catching on the simulated catching site, the
// whole remote-site pipeline per throw — the launcher's shipped pattern with
// its scatter, the ball's true flight, both cameras rendered with noise,
// blur and uneven light, the stereo tracker, the ball EKF, the catch point
// re-chosen on every estimate, the arm's joint trajectories, the judge.
//
//   build/tests/bench_catching [--throws N] [--seed S]
//
// Prints JSON lines: one per throw ("throw"), then the summary ("summary"):
// the catch rate, the error of the impact point predicted 0.5 s before
// impact (median, p95), and the vision pipeline's time per stereo pair
// (median, p99). Targets: catch rate ≥ 80 %, median impact error ≤ 3 cm,
// median vision time ≤ 2 ms.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <string>
#include <vector>

#include "robot_agent/catching/catching_site.hpp"
#include "shared/core/error.hpp"
#include "shared/models/ballistics.hpp"
#include "shared/world/world_map.hpp"
#include "tests/bench/bench_args.hpp"

namespace {

using namespace leadtime;
using namespace std::chrono_literals;
using std::chrono::nanoseconds;

using benchmarks::percentile;

// Where the estimate says the ball crosses the window's plane (room frame,
// no clamping to the window): the impact point predicted from it.
std::optional<Eigen::Vector3d> predicted_crossing(const models::BallisticsParams& ballistics,
                                                  const models::BallEstimate& e, double plane_x_room) {
  models::BallState s = e.state;
  for (double t = 0.0; t < 3.0 && s.position_m.x() > plane_x_room; t += models::max_ballistic_step_s) {
    const models::BallState next = models::ballistic_step(ballistics, s, models::max_ballistic_step_s);
    if (next.position_m.x() <= plane_x_room) {
      const double f = (s.position_m.x() - plane_x_room) / (s.position_m.x() - next.position_m.x());
      return s.position_m + f * (next.position_m - s.position_m);
    }
    s = next;
  }
  return std::nullopt;
}

struct Recorder final : agent::CatchingSiteObserver {
  std::vector<models::BallEstimate> estimates;  // this throw's, in flight
  std::vector<double> vision_ms;
  std::optional<agent::ThrowRecord> ended;
  std::uint32_t throw_number = 0;

  void on_frame(const agent::SiteFrame& f) override {
    vision_ms.push_back(std::chrono::duration<double, std::milli>(f.vision_duration).count());
    if (f.ball_in_flight && f.estimate.valid && f.throw_number == throw_number) estimates.push_back(f.estimate);
  }
  void on_throw_end(const agent::ThrowRecord& r) override { ended = r; }
};

struct Options {
  int throws = 500;
  std::uint64_t seed = 1;
};

Options parse(int argc, char** argv) {
  long long throws = 500, seed = 1;
  benchmarks::parse_flags(argc, argv,
                          "bench_catching [--throws N (500)] [--seed S (1)]: automatic catching on the simulated site, "
                          "JSON lines",
                          {{"--throws", &throws}, {"--seed", &seed}});
  return Options{static_cast<int>(throws), static_cast<std::uint64_t>(seed)};
}

}  // namespace

int main(int argc, char** argv) try {
  const Options options = parse(argc, argv);
  const world::WorldMap map = world::load_world_map(std::string(LEADTIME_MAPS_DIR) + "/catching.map");
  agent::CatchingSiteParams params = agent::simulated_catching_site(
      map, std::string(LEADTIME_PATTERNS_DIR) + "/catching-window.throws",
      std::string(LEADTIME_CALIBRATIONS_DIR) + "/sim_stereo.yml", options.seed);
  nanoseconds now{0};
  agent::CatchingSite site(params, now);
  site.command_arm(1, models::ArmControl::automatic, Eigen::Vector3d::Zero());
  const double plane_x_room =
      (params.placement.room_T_base * Eigen::Vector3d(site.arm().window().plane_x_m, 0.0, 0.0)).x();

  Recorder recorder;
  int caught = 0;
  std::vector<double> impact_error_m;
  std::vector<double> closest_m;
  const auto wall_start = std::chrono::steady_clock::now();
  for (int n = 1; n <= options.throws; ++n) {
    recorder.estimates.clear();
    recorder.ended.reset();
    recorder.throw_number = static_cast<std::uint32_t>(n);
    site.request_throw(static_cast<std::uint32_t>(n));
    while (!recorder.ended) {
      now += 10ms;
      site.advance(now, recorder);
      if (now > 3600s) throw Error("a throw never ended");
    }
    const agent::ThrowRecord& r = *recorder.ended;
    if (r.outcome == agent::ThrowOutcome::caught) ++caught;
    closest_m.push_back(r.closest_m);
    // The prediction from the last estimate at least 0.5 s before the impact.
    std::optional<double> error;
    if (r.crossing_m) {
      const models::BallEstimate* before = nullptr;
      for (const auto& e : recorder.estimates) {
        if (e.time <= r.crossing_time - 500ms) before = &e;
      }
      if (before != nullptr) {
        if (const auto p = predicted_crossing(params.filter.ballistics, *before, plane_x_room)) {
          error = (*p - *r.crossing_m).norm();
          impact_error_m.push_back(*error);
        }
      }
    }
    std::printf(
        "{\"record\":\"throw\",\"throw\":%d,\"pan_deg\":%.2f,\"tilt_deg\":%.2f,\"speed_mps\":%.2f,\"caught\":%s,"
        "\"closest_m\":%.4f,\"flight_s\":%.3f,\"impact_error_0_5s_m\":%s}\n",
        n, r.setting.pan_deg, r.setting.tilt_deg, r.setting.speed_mps,
        r.outcome == agent::ThrowOutcome::caught ? "true" : "false", r.closest_m,
        std::chrono::duration<double>(r.ended_at - r.launched_at).count(),
        error ? std::to_string(*error).c_str() : "null");
    // Let the next ball load.
    now += params.reload;
    site.advance(now, recorder);
  }
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  const auto& c = site.counters();
  std::printf(
      "{\"record\":\"summary\",\"throws\":%d,\"caught\":%d,\"catch_rate\":%.4f,\"catch_rate_target\":0.80,"
      "\"impact_error_0_5s_median_m\":%.4f,\"impact_error_0_5s_p95_m\":%.4f,\"impact_error_target_median_m\":0.03,"
      "\"impact_predictions\":%zu,\"closest_median_m\":%.4f,\"vision_median_ms\":%.3f,\"vision_p99_ms\":%.3f,"
      "\"vision_target_median_ms\":2.0,\"frames\":%llu,\"frames_seen\":%llu,\"filter_outliers\":%llu,"
      "\"arm_refused_targets\":%llu,\"wall_s\":%.1f}\n",
      options.throws, caught, static_cast<double>(caught) / options.throws, percentile(impact_error_m, 0.5),
      percentile(impact_error_m, 0.95), impact_error_m.size(), percentile(closest_m, 0.5),
      percentile(recorder.vision_ms, 0.5), percentile(recorder.vision_ms, 0.99),
      static_cast<unsigned long long>(c.frames), static_cast<unsigned long long>(c.seen),
      static_cast<unsigned long long>(c.filter_outliers),
      static_cast<unsigned long long>(site.arm().counters().refused_targets), wall_s);
  return 0;
} catch (const leadtime::Error& e) {
  std::fprintf(stderr, "bench_catching: %s\n", e.what());
  return 2;
}
