// Costs of the per-sample work both programs do on every datagram and every
// control step (the catching arm's: one inverse kinematics solve, one joint
// trajectory plan, one controller step). Prints one JSON object per
// benchmark on its own line.
// Run: build/tests/leadtime_bench
#include <benchmark/benchmark.h>

#include <array>
#include <cstdio>

#include "shared/models/arm_ik.hpp"
#include "shared/models/diff_drive.hpp"
#include "shared/models/joint_trajectory.hpp"
#include "shared/protocol/wire.hpp"

namespace {

using namespace leadtime;

wire::Datagram sample_command() {
  wire::Datagram d;
  d.header = {wire::MessageType::drive_command, 7, 42, std::chrono::nanoseconds(1'000'000'000), 0};
  d.payload = wire::DriveCommand{std::chrono::nanoseconds(1'100'000'000), 1.0, -0.5};
  return d;
}

void BM_EncodeCommand(benchmark::State& state) {
  const auto d = sample_command();
  std::array<std::byte, wire::max_datagram_size> buf{};
  for (auto _ : state) {
    benchmark::DoNotOptimize(wire::encode(d, buf));
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_EncodeCommand);

void BM_DecodeCommand(benchmark::State& state) {
  std::array<std::byte, wire::max_datagram_size> buf{};
  const std::size_t n = wire::encode(sample_command(), buf);
  wire::Datagram out;
  for (auto _ : state) {
    benchmark::DoNotOptimize(wire::decode(std::span<const std::byte>(buf.data(), n), out));
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_DecodeCommand);

void BM_DriveStep(benchmark::State& state) {
  const drive::Params p;
  drive::State s;
  const drive::Command c{1.0, 0.7};
  for (auto _ : state) {
    s = drive::step(p, s, c, std::chrono::duration<double>(0.001));
    benchmark::DoNotOptimize(s);
  }
}
BENCHMARK(BM_DriveStep);

// Can positions over the catching window (0.45 m ahead, 60×60 cm), a 16×16 grid.
std::array<Eigen::Vector3d, 256> window_targets() {
  std::array<Eigen::Vector3d, 256> targets;
  for (std::size_t i = 0; i < targets.size(); ++i) {
    targets[i] = {0.45, -0.3 + 0.04 * static_cast<double>(i % 16), 0.2 + 0.04 * static_cast<double>(i / 16)};
  }
  return targets;
}

void BM_ArmInverseKinematics(benchmark::State& state) {
  const models::ArmGeometry& arm = *models::find_arm_model("puma-like");
  const auto targets = window_targets();
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(models::solve_ik(arm, targets[i], models::default_approach(), arm.home_rad));
    i = (i + 1) % targets.size();
  }
}
BENCHMARK(BM_ArmInverseKinematics);

void BM_ArmPlanCanMove(benchmark::State& state) {
  const models::ArmGeometry& arm = *models::find_arm_model("puma-like");
  const models::JointLimits limits = models::powercube_limits();
  const auto targets = window_targets();
  models::JointState start;
  start.q_rad = arm.home_rad;
  start.qd_radps << 1.0, -0.5, 0.5, 0.0, 2.0, 0.0;
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(models::plan_can_move(arm, limits, start, targets[i], models::default_approach()));
    i = (i + 1) % targets.size();
  }
}
BENCHMARK(BM_ArmPlanCanMove);

void BM_ArmControllerStep(benchmark::State& state) {
  const models::ArmGeometry& arm = *models::find_arm_model("puma-like");
  const models::JointLimits limits = models::powercube_limits();
  const models::JointVector goal =
      models::solve_ik(arm, {0.45, 0.3, 0.8}, models::default_approach(), arm.home_rad).q_rad;
  models::JointState s;
  s.q_rad = arm.home_rad;
  for (auto _ : state) {
    const auto next = models::step(limits, s, goal, std::chrono::duration<double>(0.001));
    s = next && next->q_rad != goal ? *next : models::JointState{arm.home_rad, {}, {}};  // start over on arrival
    benchmark::DoNotOptimize(s);
  }
}
BENCHMARK(BM_ArmControllerStep);

// One JSON line per benchmark run, for scripts and the README's figures.
class JsonLinesReporter : public benchmark::BenchmarkReporter {
 public:
  bool ReportContext(const Context&) override { return true; }
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const auto& run : runs) {
      const double ns = run.GetAdjustedRealTime() * benchmark::GetTimeUnitMultiplier(benchmark::kNanosecond) /
                        benchmark::GetTimeUnitMultiplier(run.time_unit);
      std::printf("{\"benchmark\":\"%s\",\"iterations\":%lld,\"ns_per_op\":%.2f}\n",
                  run.benchmark_name().c_str(), static_cast<long long>(run.iterations), ns);
    }
    std::fflush(stdout);
  }
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 2;
  JsonLinesReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
