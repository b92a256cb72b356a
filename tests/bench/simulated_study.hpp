#pragma once

// bench_intent's simulated study (thesis §4.6's design, not its subjects):
// synthetic subjects of mixed skill (tests/subject/subject_model.hpp) catch
// the launcher pattern's throws under systems A, B and C, over links of 0
// and 200 ms each way, closed-loop on a virtual clock through the real
// session (tests/support/catching_rig.hpp: SessionCore with its catching
// link, predictor and operator-intent stage) and the real agent core on the
// SIMULATED catching site (ball EKF, arm, judge). The balls come from the
// launcher pattern with the launcher's scatter, flown with the site's drag
// model; to keep the study fast the cameras are left out: the site plays
// each flight as a recording, its true positions every 20 ms with 2 mm of
// noise (the vision's own accuracy is bench_catching's). Each subject reads the session's snapshot at the
// console's stream rate, as a console would show it, and sends arm targets
// at 100 Hz with source "synthetic". Trials run as the study runner runs
// them: the arm at home for 500 ms, a throw asked for, its outcome awaited.
// τv is the session's adaptive choice (the one-way delay's p99 + margin).

#include <Eigen/Core>
#include <chrono>
#include <cstdint>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "robot_agent/catching/catching_site.hpp"
#include "robot_agent/catching/launcher.hpp"
#include "shared/models/ballistics.hpp"
#include "tests/subject/subject_model.hpp"
#include "server/session/assistance.hpp"
#include "server/session/catching_room.hpp"
#include "shared/models/arm_controller.hpp"
#include "tests/support/catching_rig.hpp"

namespace leadtime::benchmarks {

struct StudySubject {
  std::string code;  // S01 …
  intent::Skill skill = intent::Skill::intermediate;
  std::uint64_t seed = 1;
};

struct StudyCondition {
  server::AssistSystem system = server::AssistSystem::A;
  int one_way_delay_ms = 0;
};

struct ConditionResult {
  int throws = 0;
  int catches = 0;
  int attempts = 0;   // catch_intent events
  int takeovers = 0;  // assist_takeover events
  int no_outcome = 0; // throws that never ended (timed out)
  double virtual_delay_ms = 0.0;
  std::uint64_t targets = 0;
  double closest_mean_m = 0.0;
};

struct StudyRig {
  agent::CatchingSiteParams site;
  models::ArmPlacement placement;
  Eigen::Vector3d home_base_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d home_rim_m = Eigen::Vector3d::Zero();
};

// `throws` flights of the site's pattern (cycled), each fired with the launcher's scatter and
// flown until it is past the arm, as the site would play a recording of them.
inline std::vector<agent::RecordedThrow> launched_flights(const agent::CatchingSiteParams& site, int throws,
                                                          std::uint64_t seed) {
  agent::Launcher launcher(site.launcher, static_cast<unsigned>(seed));
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.002);
  std::vector<agent::RecordedThrow> flights;
  const double dt = 0.001;
  for (int i = 0; i < throws; ++i) {
    agent::RecordedThrow flight;
    flight.number = i + 1;
    models::BallState ball = launcher.fire(site.pattern[static_cast<std::size_t>(i) % site.pattern.size()]);
    for (int k = 0; k <= 2000 && ball.position_m.x() > -1.0 && ball.position_m.z() > site.ball_radius_m; ++k) {
      if (k % 20 == 0) {
        const Eigen::Vector3d seen = ball.position_m + Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
        flight.points.push_back({k * dt, seen});
      }
      ball = models::ballistic_step(site.filter.ballistics, ball, dt);
    }
    flights.push_back(std::move(flight));
  }
  return flights;
}

inline StudyRig study_rig(const world::WorldMap& map, const std::string& pattern, const std::string& calibration) {
  StudyRig r;
  r.site = agent::simulated_catching_site(map, pattern, calibration, 1);
  r.placement = models::place_arm(*map.arm);
  const models::CanPose home = models::can_pose(r.placement, r.placement.arm->home_rad);
  r.home_rim_m = home.rim_centre_m;
  r.home_base_m = home.rim_centre_m - r.placement.arm->can_depth_m * home.axis;
  return r;
}

// One subject under one condition: `throws` trials in a fresh session.
inline ConditionResult run_condition(const StudyRig& study, const StudySubject& subject, const StudyCondition& condition,
                                     int throws, std::uint64_t site_seed) {
  using namespace std::chrono_literals;
  using std::chrono::nanoseconds;
  testing::CatchingRig rig;
  rig.arm = study.placement;
  rig.config.adaptive_virtual_delay = true;
  const std::string delay = "delay=" + std::to_string(condition.one_way_delay_ms) + "ms";
  rig.up_profile = link::LinkProfile::parse(delay);
  rig.down_profile = link::LinkProfile::parse(delay);
  rig.start();
  agent::CatchingSiteParams site = study.site;
  site.recorded = launched_flights(site, throws, site_seed);  // the same throws for the subject under every condition
  rig.use_simulated_site(site);
  rig.run(2s);  // clock sync, τv settled, the arm at home
  server::CatchingRoom& link = *rig.session->room_as<server::CatchingRoom>();
  link.set_automatic_when_idle(false);  // as a study block of A, B or C
  link.set_assist_system(condition.system);

  intent::SubjectParams params;
  params.skill = subject.skill;
  params.seed = subject.seed;
  params.rate_hz = 100.0;
  params.home_base_m = study.home_base_m;
  params.home_rim_m = study.home_rim_m;
  intent::SubjectModel model(params);

  const nanoseconds origin = rig.now;
  const nanoseconds view_period = nanoseconds(16'666'667);  // a 60 Hz state stream
  const nanoseconds target_period = 10ms;
  nanoseconds next_view = rig.now, next_target = rig.now;
  std::vector<intent::ViewTrajectoryPoint> trajectory;
  std::optional<server::ThrowOutcome> last;
  std::int64_t sequence = 0;
  ConditionResult out;
  const auto tick = [&] {
    const double t_s = std::chrono::duration<double>(rig.now - origin).count();
    if (rig.now >= next_view) {
      const server::CatchingSnapshot shown = link.snapshot(rig.now, rig.session->virtual_delay());
      intent::ConsoleView view;
      view.time_s = t_s;
      if (shown.ball) {
        view.ball = intent::ViewBall{shown.ball->estimate.state.position_m, shown.ball->in_flight, shown.ball->throw_number};
      }
      trajectory.clear();
      for (const auto& f : shown.trajectory) trajectory.push_back({f.t_s, f.centre_m});
      view.trajectory = trajectory;
      if (shown.last_throw) view.last_throw = shown.last_throw->throw_number;
      last = shown.last_throw;
      model.observe(view);
      next_view += view_period;
    }
    if (rig.now >= next_target) {
      if (const auto target = model.target_at(t_s)) {
        (void)rig.session->on_arm_target(rig.now, {++sequence, t_s * 1000.0, target->base_m, "synthetic"});
        ++out.targets;
      }
      next_target += target_period;
    }
  };
  const auto step = [&] { rig.run(1ms, tick); };

  double closest_sum_m = 0.0;
  for (int i = 0; i < throws; ++i) {
    // The runner's trial: the arm at home for 500 ms (the subject brings it back), then "go".
    nanoseconds held{0};
    for (nanoseconds waited{0}; held < 500ms && waited < 15s; waited += 1ms) {
      step();
      held = link.arm_at_home() ? held + 1ms : nanoseconds{0};
    }
    const auto number = rig.session->request_throw(rig.now);
    if (!number) break;
    ++out.throws;
    bool ended = false;
    for (nanoseconds waited{0}; waited < 8s && !ended; waited += 1ms) {
      step();
      ended = last && last->throw_number >= number.value();
    }
    if (!ended) {
      ++out.no_outcome;
      continue;
    }
    out.catches += last->caught;
    closest_sum_m += last->closest_m;
  }
  out.attempts = rig.records.count("catch_intent");
  out.takeovers = rig.records.count("assist_takeover");
  out.virtual_delay_ms = std::chrono::duration<double, std::milli>(rig.session->virtual_delay()).count();
  const int judged = out.throws - out.no_outcome;
  out.closest_mean_m = judged > 0 ? closest_sum_m / judged : 0.0;
  return out;
}

}  // namespace leadtime::benchmarks
