// Costs of the per-sample work both programs do on every datagram and every
// control step. Prints one JSON object per benchmark on its own line.
// Run: build/tests/leadtime_bench
#include <benchmark/benchmark.h>

#include <array>
#include <cstdio>

#include "shared/models/diff_drive.hpp"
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
