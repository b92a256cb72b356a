#pragma once

// Google Benchmark's aggregate results (mean, median, stddev) as JSON lines
// on standard output, one per benchmark and statistic, for the bench
// programs; the medians are also kept for a program's own summary.

#include <benchmark/benchmark.h>

#include <cstdio>
#include <string>
#include <utility>
#include <vector>

namespace leadtime::benchmarks {

class JsonLinesReporter : public benchmark::BenchmarkReporter {
 public:
  bool ReportContext(const Context&) override { return true; }

  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      if (r.run_type != Run::RT_Aggregate || r.aggregate_name == "cv") continue;
      std::printf(
          "{\"benchmark\":\"%s\",\"statistic\":\"%s\",\"real_time_us\":%.3f,\"cpu_time_us\":%.3f,"
          "\"iterations\":%lld}\n",
          r.run_name.function_name.c_str(), r.aggregate_name.c_str(), r.GetAdjustedRealTime(), r.GetAdjustedCPUTime(),
          static_cast<long long>(r.iterations));
      if (r.aggregate_name == "median") medians.emplace_back(r.run_name.function_name, r.GetAdjustedRealTime());
    }
    std::fflush(stdout);
  }

  // (benchmark, median real time [µs]) in the order they ran.
  std::vector<std::pair<std::string, double>> medians;
};

}  // namespace leadtime::benchmarks
