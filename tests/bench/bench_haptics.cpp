// bench_haptics: what the obstacle force (thesis §3.3.2) costs in one haptic
// cycle, against the thesis's own way of finding obstacle points.
//
// The office map (shared/data/maps/office.map) filled up with seeded chairs, boxes and
// stools to 100 obstacles; a seeded set of robot poses (free of contact) and
// handle commands. For each case:
//   fast   ObstacleField::compute: 40×40 (v, κ) samples, the braking arcs
//          swept against the grown map, one free-distance query per κ
//          column and travel direction, bodies culled once per cycle
//   naive  every sample within the limits tested at its stop point only,
//          point-in-grown-shape against every obstacle and wall, no culling
//          (the thesis's test, Fig. 3.8), then the same walks and force
// and, over all samples within the limits, how the two verdicts compare: a
// stop point inside something must mean a swept collision (stop_point_only
// must be 0); swept_only counts braking arcs that run into something yet
// stop on free floor, beyond it: what testing stop points misses.
//
// Then the whole haptic cycle (server/haptics/haptic_loop.hpp: device sample,
// predictor step, spring, damping, zero pull, obstacle force, coupling) on
// the same map with a device circling the robot through the room, and last
// 10 s of the real 1 kHz haptics thread while another thread keeps the other
// core busy, reporting |period − 1 ms|.
//
// Prints one JSON object per line: Google Benchmark's runs (aggregates of 5
// repetitions), then the figures from timing every case on its own.
//
//   build-geo/tests/bench_haptics [--map FILE] [--cases N] [--benchmark_filter=...]

#include <benchmark/benchmark.h>

#include "tests/bench/json_lines_reporter.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <new>
#include <numbers>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "server/haptics/haptic_loop.hpp"
#include "server/haptics/haptic_thread.hpp"
#include "server/haptics/obstacle_field.hpp"
#include "shared/core/clock.hpp"
#include "shared/world/collision_world.hpp"
#include "shared/world/geometry.hpp"
#include "shared/world/world_map.hpp"
#include "tests/bench/allocation_counter.hpp"  // counts heap allocations: the haptic-cycle code makes none


namespace {

using namespace leadtime;
using haptics::ObstacleField;
using haptics::ObstacleFieldParams;
using haptics::ObstacleForce;
using haptics::ObstacleSamples;
using haptics::SampleVerdict;
using world::Point2;
using world::Pose2;

constexpr double pi = std::numbers::pi;
constexpr std::size_t target_obstacles = 100;

// ---- the scene ----

bool fits_in_room(const world::WorldMap& map, const world::Footprint& f) {
  if (f.kind == world::Footprint::Kind::circle) {
    return world::inside_polygon(f.centre, map.room.outline) &&
           world::distance_to_outline(f.centre, map.room.outline) >= f.radius_m;
  }
  return std::all_of(f.vertices.begin(), f.vertices.end(),
                     [&](const Point2& p) { return world::inside_polygon(p, map.room.outline); });
}

// The office, then seeded chairs, boxes and stools until it holds 100 obstacles.
world::WorldMap furnished(world::WorldMap map, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int made = 0;
  while (map.obstacle_count() < target_obstacles) {
    world::Entity e;
    e.kind = world::Entity::Kind::object;
    e.name = "extra-" + std::to_string(++made);
    e.pose = {-1.0 + 8.0 * u(rng), -3.0 + 6.0 * u(rng), 2.0 * pi * u(rng)};
    const int kind = static_cast<int>(rng() % 3);
    if (kind == 2) {
      e.model = "stool";
      e.footprint.kind = world::Footprint::Kind::circle;
      e.footprint.centre = {e.pose.x_m, e.pose.y_m};
      e.footprint.radius_m = 0.12 + 0.1 * u(rng);
    } else {
      e.model = kind == 0 ? "chair" : "box";
      e.length_m = kind == 0 ? 0.45 : 0.25 + 0.4 * u(rng);
      e.width_m = kind == 0 ? 0.45 : 0.25 + 0.3 * u(rng);
      const double hl = 0.5 * e.length_m, hw = 0.5 * e.width_m;
      e.footprint.kind = world::Footprint::Kind::polygon;
      e.footprint.vertices = {to_world(e.pose, {-hl, -hw}), to_world(e.pose, {hl, -hw}), to_world(e.pose, {hl, hw}),
                              to_world(e.pose, {-hl, hw})};
    }
    if (fits_in_room(map, e.footprint)) map.entities.push_back(std::move(e));
  }
  return map;
}

struct Case {
  Pose2 robot;
  drive::Command handle;
};

std::vector<Case> cases_in(const world::CollisionWorld& w, std::size_t n, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Case> out;
  while (out.size() < n) {
    const Pose2 p{-1.0 + 8.0 * u(rng), -3.0 + 6.0 * u(rng), pi * (2.0 * u(rng) - 1.0)};
    if (world::disc_collides(w, p.x_m, p.y_m)) continue;
    out.push_back({p, {3.0 * u(rng) - 1.5, 10.0 * u(rng) - 5.0}});
  }
  return out;
}

// ---- the naive reference: stop points only, every obstacle, no culling ----

// Squared distance from q to the segment a–b.
double distance2_to_segment(const Point2& q, const Point2& a, const Point2& b) noexcept {
  const double ex = b.x_m - a.x_m, ey = b.y_m - a.y_m;
  const double qx = q.x_m - a.x_m, qy = q.y_m - a.y_m;
  const double t = std::clamp((qx * ex + qy * ey) / (ex * ex + ey * ey), 0.0, 1.0);
  const double dx = qx - t * ex, dy = qy - t * ey;
  return dx * dx + dy * dy;
}

bool near_outline(const Point2& q, const std::vector<Point2>& outline, double r2) noexcept {
  for (std::size_t i = 0, n = outline.size(); i < n; ++i) {
    if (distance2_to_segment(q, outline[i], outline[(i + 1) % n]) < r2) return true;
  }
  return false;
}

class StopPointField {
 public:
  StopPointField(const world::WorldMap& map, double radius_m, const ObstacleFieldParams& p)
      : map_(map), r_(radius_m), p_(p) {}

  // A robot disc centred at q overlaps a grown obstacle or wall, or q is outside the room.
  [[nodiscard]] bool hits(const Point2& q) const noexcept {
    const auto& room = map_.room.outline;
    const double r2 = r_ * r_;
    if (!world::inside_polygon(q, room) || near_outline(q, room, r2)) return true;
    for (const auto& e : map_.entities) {
      const auto& f = e.footprint;
      switch (f.kind) {
        case world::Footprint::Kind::none:
          break;
        case world::Footprint::Kind::circle: {
          const double dx = q.x_m - f.centre.x_m, dy = q.y_m - f.centre.y_m;
          const double rr = f.radius_m + r_;
          if (dx * dx + dy * dy < rr * rr) return true;
          break;
        }
        case world::Footprint::Kind::polygon:
          if (world::inside_polygon(q, f.vertices) || near_outline(q, f.vertices, r2)) return true;
          break;
      }
    }
    return false;
  }

  // Every sample's stop-point verdict, then the walks and the force of eq. 3.8.
  ObstacleForce compute(const Pose2& robot, const drive::Command& handle, ObstacleSamples& s) const noexcept {
    const std::size_t nv = p_.speed_samples, nk = p_.curvature_samples;
    const double dv = p_.speed_span_mps / static_cast<double>(nv - 1);
    const double dk = p_.curvature_span_per_m / static_cast<double>(nk - 1);
    s.speed_samples = nv;
    s.curvature_samples = nk;
    s.collision_count = 0;
    for (std::size_t i = 0; i < nv; ++i) s.speed_mps[i] = handle.speed_mps + (i - 0.5 * (nv - 1.0)) * dv;
    for (std::size_t j = 0; j < nk; ++j) s.curvature_per_m[j] = handle.curvature_per_m + (j - 0.5 * (nk - 1.0)) * dk;
    const double c = std::cos(robot.heading_rad), sn = std::sin(robot.heading_rad);
    for (std::size_t j = 0; j < nk; ++j) {
      const double k = s.curvature_per_m[j];
      for (std::size_t i = 0; i < nv; ++i) {
        const double v = s.speed_mps[i];
        SampleVerdict verdict = SampleVerdict::outside_limits;
        if (std::abs(v) <= p_.max_speed_mps && std::abs(k) <= p_.max_curvature_per_m) {
          // The stop point: s = v²/2a along the arc, backwards for v < 0.
          const double u = std::copysign(v * v / (2.0 * p_.brake_decel_mps2), v);
          const double turn = k * u;
          const double fwd = std::abs(k) < 1e-9 ? u : std::sin(turn) / k;
          const double side = std::abs(k) < 1e-9 ? 0.5 * k * u * u : (1.0 - std::cos(turn)) / k;
          const Point2 q{robot.x_m + fwd * c - side * sn, robot.y_m + fwd * sn + side * c};
          verdict = v != 0.0 && hits(q) ? SampleVerdict::collides : SampleVerdict::free;
        }
        s.verdicts[j * nv + i] = verdict;
      }
    }
    ObstacleForce f;
    const auto at = p_.mapping.to_handle(handle);
    for (std::size_t j = 0; j < nk; ++j) {
      const auto take = [&](std::size_t i) {
        const SampleVerdict verdict = s.verdict(i, j);
        if (verdict == SampleVerdict::outside_limits) return false;
        ++f.samples_tested;
        if (verdict != SampleVerdict::collides) return false;
        const auto q = p_.mapping.to_handle(s.speed_mps[i], s.curvature_per_m[j]);
        const double dx = q.x_m - at.x_m, dy = q.y_m - at.y_m;
        const double r = std::max(std::hypot(dx, dy), p_.min_distance_m);
        f.fx_n -= p_.k_obstacle_n_m2 * dx / (r * r * r);
        f.fy_n -= p_.k_obstacle_n_m2 * dy / (r * r * r);
        s.collisions[s.collision_count++] = {s.speed_mps[i], s.curvature_per_m[j]};
        ++f.collision_points;
        return true;
      };
      for (std::size_t i = nv / 2; i < nv; ++i) {
        if (take(i)) break;
      }
      for (std::size_t i = nv / 2; i-- > 0;) {
        if (take(i)) break;
      }
    }
    return f;
  }

 private:
  const world::WorldMap& map_;
  double r_;
  ObstacleFieldParams p_;
};

// ---- shared state for the Google Benchmark runs ----

struct Bench {
  world::WorldMap map;
  std::unique_ptr<world::CollisionWorld> collision;
  std::unique_ptr<ObstacleField> field;
  std::unique_ptr<StopPointField> naive;
  std::vector<Case> cases;
};
Bench* bench = nullptr;

void BM_ObstacleField(benchmark::State& state) {
  std::size_t k = 0;
  for (auto _ : state) {
    const Case& c = bench->cases[k++ % bench->cases.size()];
    benchmark::DoNotOptimize(bench->field->compute(c.robot, c.handle));
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}

void BM_NaiveStopPoints(benchmark::State& state) {
  std::size_t k = 0;
  ObstacleSamples s;
  for (auto _ : state) {
    const Case& c = bench->cases[k++ % bench->cases.size()];
    benchmark::DoNotOptimize(bench->naive->compute(c.robot, c.handle, s));
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}

// ---- the whole haptic cycle ----

// A haptic loop whose device circles the robot through the office at up to
// 1 m/s (0.9 m radius, clear of the walls), the driving room's part played
// here: every 50 ms the handle's command goes to the predictor, as the link
// sends it, and every millisecond the predictor steps and publishes (on the
// link's thread in the server; timed here with the haptic cycle, so the
// figure is the whole predictive cycle).
struct CycleRig {
  static constexpr auto tau = std::chrono::milliseconds(100);
  std::unique_ptr<haptics::HapticChannels> channels = std::make_unique<haptics::HapticChannels>();
  std::unique_ptr<predict::SmithPredictor> predictor = std::make_unique<predict::SmithPredictor>(predict::PredictorParams{});
  std::unique_ptr<haptics::HapticLoop> loop;
  std::chrono::nanoseconds now{std::chrono::seconds(100)};
  std::uint64_t sequence = 0;

  explicit CycleRig(const ObstacleField& field) {
    predictor->reset(now, tau, drive::State{});
    loop = std::make_unique<haptics::HapticLoop>(haptics::HapticLoopParams{}, *channels, &field, now);
  }

  void device_at(std::chrono::nanoseconds t) noexcept {
    const double ts = std::chrono::duration<double>(t).count();
    const haptics::HandleMapping m;
    const haptics::HandlePoint h = m.to_handle(0.6 + 0.4 * std::sin(0.5 * ts), -1.1 + 0.2 * std::sin(0.3 * ts));
    bridge_wire::DeviceFrame f;
    f.sequence = ++sequence;
    f.position_m = {h.x_m, h.y_m, 0.0};
    f.flags = bridge_wire::device_engaged;
    channels->device.publish(haptics::DeviceInput{f, t, true});
  }

  void link(std::chrono::nanoseconds t) noexcept {
    haptics::HandleCommand c;
    if (t % std::chrono::milliseconds(50) == std::chrono::nanoseconds{0} && channels->command.take(c) && c.live) {
      (void)predictor->on_command(t + tau, c.command);
    }
    predictor->advance(t);
    channels->prediction.publish(predictor->prediction());
  }

  // One 1 ms cycle on the virtual clock.
  void cycle() noexcept {
    now += std::chrono::milliseconds(1);
    device_at(now);
    link(now);
    loop->step(now);
  }
};

const ObstacleField* cycle_field = nullptr;

void BM_HapticCycle(benchmark::State& state) {
  CycleRig rig(*cycle_field);
  for (int i = 0; i < 2000; ++i) rig.cycle();  // under way
  for (auto _ : state) {
    rig.cycle();
    benchmark::DoNotOptimize(rig.loop->last());
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}


// ---- per-case timing ----

struct Spread {
  double median, p90, p99, max, mean;
};

Spread spread_of(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const auto at = [&](double q) { return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))]; };
  double sum = 0.0;
  for (const double x : v) sum += x;
  return {at(0.5), at(0.9), at(0.99), v.back(), sum / static_cast<double>(v.size())};
}

// Mean time of `repeat` back-to-back calls of f(case), per case [µs].
template <typename F>
std::vector<double> time_each(const std::vector<Case>& cases, int repeat, F&& f) {
  std::vector<double> us;
  us.reserve(cases.size());
  for (const Case& c : cases) {
    const auto t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < repeat; ++k) f(c);
    const auto t1 = std::chrono::steady_clock::now();
    us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count() / repeat);
  }
  return us;
}

void print_spread(const char* figure, const Spread& s, const char* extra) {
  std::printf(
      "{\"figure\":\"%s\",\"median_us\":%.2f,\"p90_us\":%.2f,\"p99_us\":%.2f,\"max_us\":%.2f,"
      "\"mean_us\":%.2f%s}\n",
      figure, s.median, s.p90, s.p99, s.max, s.mean, extra);
}

}  // namespace

int main(int argc, char** argv) {
  std::string map_file = std::string(LEADTIME_MAPS_DIR) + "/office.map";
  std::size_t case_count = 1000;
  std::vector<char*> rest{argv[0]};
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--map") == 0 && i + 1 < argc) {
      map_file = argv[++i];
    } else if (std::strcmp(argv[i], "--cases") == 0 && i + 1 < argc) {
      case_count = std::max<std::size_t>(1, std::strtoul(argv[++i], nullptr, 10));
    } else {
      rest.push_back(argv[i]);
    }
  }
  int rest_count = static_cast<int>(rest.size());
  benchmark::Initialize(&rest_count, rest.data());
  if (benchmark::ReportUnrecognizedArguments(rest_count, rest.data())) return 2;

  std::mt19937_64 rng(20261214);
  Bench b;
  b.map = furnished(world::load_world_map(map_file), rng);
  const drive::Params robot;
  const ObstacleFieldParams params = ObstacleFieldParams::for_robot(robot, haptics::HandleMapping{});
  b.collision = std::make_unique<world::CollisionWorld>(b.map, robot.radius_m);
  b.field = std::make_unique<ObstacleField>(*b.collision, params);
  b.naive = std::make_unique<StopPointField>(b.map, robot.radius_m, params);
  b.cases = cases_in(*b.collision, case_count, rng);
  bench = &b;
  std::printf(
      "{\"figure\":\"setup\",\"map\":\"%s\",\"obstacles\":%zu,\"walls\":%zu,\"bodies\":%zu,\"cases\":%zu,"
      "\"grid\":\"%zux%zu\",\"robot_radius_m\":%.2f,\"brake_decel_mps2\":%.2f}\n",
      map_file.c_str(), b.map.obstacle_count(), b.map.room.outline.size(), b.collision->bodies().size(), b.cases.size(),
      params.speed_samples, params.curvature_samples, robot.radius_m, params.brake_decel_mps2);

  // Google Benchmark: the mean over the cases, 5 repetitions.
  benchmark::RegisterBenchmark("BM_ObstacleField", BM_ObstacleField)
      ->Unit(benchmark::kMicrosecond)
      ->Repetitions(5)
      ->ReportAggregatesOnly(true);
  cycle_field = b.field.get();
  benchmark::RegisterBenchmark("BM_HapticCycle", BM_HapticCycle)
      ->Unit(benchmark::kMicrosecond)
      ->Repetitions(5)
      ->ReportAggregatesOnly(true);
  benchmark::RegisterBenchmark("BM_NaiveStopPoints", BM_NaiveStopPoints)
      ->Unit(benchmark::kMicrosecond)
      ->Repetitions(5)
      ->ReportAggregatesOnly(true);
  leadtime::benchmarks::JsonLinesReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);

  // Every case timed on its own (mean of 20 back-to-back calls).
  const auto fast_us =
      time_each(b.cases, 20, [&](const Case& c) { benchmark::DoNotOptimize(b.field->compute(c.robot, c.handle)); });
  ObstacleSamples scratch;
  const auto naive_us = time_each(
      b.cases, 5, [&](const Case& c) { benchmark::DoNotOptimize(b.naive->compute(c.robot, c.handle, scratch)); });

  // Allocations inside the haptic-cycle call.
  const std::uint64_t before = benchmarks::allocations.load();
  for (const Case& c : b.cases) benchmark::DoNotOptimize(b.field->compute(c.robot, c.handle));
  const std::uint64_t allocated = benchmarks::allocations.load() - before;

  // Verdicts over every sample within the limits, and the points each walk finds.
  std::uint64_t samples = 0, both_collide = 0, both_free = 0, swept_only = 0, stop_only = 0;
  std::uint64_t cases_swept_only = 0, fast_points = 0, naive_points = 0, same_points = 0, tested = 0;
  ObstacleSamples fast, naive, walked;
  for (const Case& c : b.cases) {
    b.field->classify(c.robot, c.handle, fast);
    const ObstacleForce nf = b.naive->compute(c.robot, c.handle, naive);
    const ObstacleForce ff = b.field->compute(c.robot, c.handle, &walked);
    tested += ff.samples_tested;
    fast_points += ff.collision_points;
    naive_points += nf.collision_points;
    same_points += ff.collision_points == nf.collision_points && std::abs(ff.fx_n - nf.fx_n) < 1e-12 &&
                   std::abs(ff.fy_n - nf.fy_n) < 1e-12;
    bool any_swept_only = false;
    for (std::size_t k = 0; k < params.speed_samples * params.curvature_samples; ++k) {
      if (fast.verdicts[k] == SampleVerdict::outside_limits) continue;
      ++samples;
      const bool f = fast.verdicts[k] == SampleVerdict::collides;
      const bool n = naive.verdicts[k] == SampleVerdict::collides;
      both_collide += f && n;
      both_free += !f && !n;
      swept_only += f && !n;
      stop_only += !f && n;
      any_swept_only = any_swept_only || (f && !n);
    }
    cases_swept_only += any_swept_only;
  }

  const Spread fs = spread_of(fast_us);
  const Spread ns = spread_of(naive_us);
  char extra[256];
  std::snprintf(extra, sizeof extra,
                ",\"target_median_us\":20,\"met\":%s,\"samples_tested_mean\":%.0f,"
                "\"collision_points_mean\":%.1f,\"allocations_per_call\":%.3f",
                fs.median <= 20.0 ? "true" : "false", static_cast<double>(tested) / b.cases.size(),
                static_cast<double>(fast_points) / b.cases.size(),
                static_cast<double>(allocated) / static_cast<double>(b.cases.size()));
  print_spread("obstacle_field", fs, extra);
  std::snprintf(extra, sizeof extra, ",\"collision_points_mean\":%.1f",
                static_cast<double>(naive_points) / b.cases.size());
  print_spread("naive_stop_points", ns, extra);
  std::printf(
      "{\"figure\":\"speedup\",\"naive_over_fast_median\":%.1f,\"naive_over_fast_mean\":%.1f,\"target\":10,"
      "\"met\":%s}\n",
      ns.median / fs.median, ns.mean / fs.mean, ns.median / fs.median >= 10.0 ? "true" : "false");
  std::printf(
      "{\"figure\":\"verdicts\",\"samples\":%llu,\"both_collide\":%llu,\"both_free\":%llu,"
      "\"swept_only\":%llu,\"stop_point_only\":%llu,\"agreeing\":%llu,\"cases\":%zu,"
      "\"cases_with_swept_only\":%llu,\"cases_with_same_force\":%llu}\n",
      static_cast<unsigned long long>(samples), static_cast<unsigned long long>(both_collide),
      static_cast<unsigned long long>(both_free), static_cast<unsigned long long>(swept_only),
      static_cast<unsigned long long>(stop_only), static_cast<unsigned long long>(both_collide + both_free),
      b.cases.size(), static_cast<unsigned long long>(cases_swept_only), static_cast<unsigned long long>(same_points));

  // The whole cycle, each one timed: 20 s of virtual time once under way.
  {
    CycleRig rig(*b.field);
    for (int i = 0; i < 2000; ++i) rig.cycle();
    std::vector<double> us;
    us.reserve(20000);
    std::size_t points = 0;
    const std::uint64_t cycle_allocations_before = benchmarks::allocations.load();
    for (int i = 0; i < 20000; ++i) {
      const auto t0 = std::chrono::steady_clock::now();
      rig.cycle();
      const auto t1 = std::chrono::steady_clock::now();
      us.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
      points += rig.loop->last().collision_points;
    }
    const std::uint64_t cycle_allocations = benchmarks::allocations.load() - cycle_allocations_before;
    const Spread cs = spread_of(us);
    std::snprintf(extra, sizeof extra,
                  ",\"target_median_us\":50,\"met\":%s,\"cycles\":%zu,\"collision_points_mean\":%.1f,"
                  "\"allocations\":%llu",
                  cs.median <= 50.0 ? "true" : "false", us.size(), static_cast<double>(points) / us.size(),
                  static_cast<unsigned long long>(cycle_allocations));
    print_spread("haptic_cycle", cs, extra);
  }

  // 10 s of the real haptics thread (SCHED_FIFO when permitted) on the system
  // clock, a device sample every millisecond, the other core kept busy.
  {
    SystemClock clock;
    auto channels = std::make_unique<haptics::HapticChannels>();
    haptics::HapticLoop loop(haptics::HapticLoopParams{}, *channels, b.field.get(), clock.now());
    haptics::HapticThread thread(loop, *channels, clock, haptics::HapticThreadOptions{1000.0, 80, "bench haptics"});
    std::atomic<bool> spinning{true};
    std::thread busy([&] {
      volatile std::uint64_t n = 0;
      while (spinning.load(std::memory_order_relaxed)) n = n + 1;
    });
    thread.start();
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    std::uint64_t sequence = 0;
    const haptics::HandleMapping m;
    while (std::chrono::steady_clock::now() < end) {
      const double ts = std::chrono::duration<double>(clock.now()).count();
      const haptics::HandlePoint h = m.to_handle(0.6 + 0.4 * std::sin(0.5 * ts), -1.1);
      bridge_wire::DeviceFrame f;
      f.sequence = ++sequence;
      f.position_m = {h.x_m, h.y_m, 0.0};
      f.flags = bridge_wire::device_engaged;
      channels->device.publish(haptics::DeviceInput{f, clock.now(), true});
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    thread.stop();
    spinning = false;
    busy.join();
    haptics::LoopStatistics stats;
    (void)channels->loop.take(stats);
    const auto& error = thread.period_error();
    const auto& periods = thread.periods();
    std::printf(
        "{\"figure\":\"haptic_thread_10s\",\"cycles\":%llu,\"realtime\":%s,\"period_p50_us\":%.1f,"
        "\"period_max_us\":%.1f,\"abs_period_error_p50_us\":%.1f,\"abs_period_error_p99_us\":%.1f,"
        "\"cycle_p50_us\":%.1f,\"cycle_p99_us\":%.1f,\"overruns\":%llu,\"other_core\":\"busy\","
        "\"target_p99_error_us\":200,\"met\":%s}\n",
        static_cast<unsigned long long>(stats.cycles), stats.realtime ? "true" : "false", in_us(periods.percentile(0.5)),
        in_us(periods.max()), in_us(error.percentile(0.5)), in_us(error.percentile(0.99)), stats.duration_p50_us,
        stats.duration_p99_us, static_cast<unsigned long long>(stats.overruns),
        in_us(error.percentile(0.99)) <= 200.0 ? "true" : "false");
  }
  benchmark::Shutdown();
  return stop_only == 0 ? 0 : 1;  // a stop point inside something that the sweep missed is a bug
}
