// bench_analyses: what a study's intent analyses (GET /api/studies/{id}/analyses,
// server/experiments/analysis_worker.hpp) cost — the whole study analysed
// from nothing, asked again with every trial's analysis kept, and asked
// again after one more trial (what the study page does after each trial) —
// with operator targets at a console's 60 Hz and at a haptic device's 1 kHz.
//
//   build/tests/bench_analyses [--trials N] [--seed S] [--repeats R]
//
// The trials are synthetic: an intermediate synthetic operator's reach
// (tests/subject/synthetic_operator.hpp) from a home 0.3 m behind the
// catching window's centre to a random point of its 60×60 cm, and a ball
// flying in a straight line 3 m to that point in 0.66–0.84 s, estimated at
// 50 Hz. Prints a JSON line per rate and case, the medians of the repeats.

#include <chrono>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "server/experiments/analysis_report.hpp"
#include "tests/subject/synthetic_operator.hpp"
#include "tests/bench/bench_args.hpp"

namespace {

using namespace leadtime;
using server::experiments::AnalysisParams;
using server::experiments::RecordedTrial;
using server::experiments::TrialAnalysisCache;

RecordedTrial make_trial(std::int64_t id, double rate_hz, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> across(-0.3, 0.3);
  std::uniform_real_distribution<double> flight(0.66, 0.84);
  const Eigen::Vector3d centre(0.10, 0.0, 1.30);
  const Eigen::Vector3d catch_point = centre + Eigen::Vector3d(0.0, across(rng), across(rng));
  const intent::ThrowCue cue{centre + Eigen::Vector3d(0.3, 0.0, 0.0), catch_point, 1.0, flight(rng)};
  const auto reach = intent::synthesize_reach(intent::SyntheticOperatorParams::for_skill(intent::Skill::intermediate),
                                              cue, rate_hz, cue.go_s + cue.arrival_s + 0.6, rng());
  RecordedTrial t;
  t.trial_id = id;
  t.subject_id = 1 + id % 10;
  t.subject_code = "S" + std::to_string(t.subject_id);
  t.system = id % 3 == 0 ? "A" : (id % 3 == 1 ? "B" : "C");
  t.caught = id % 4 == 0;
  t.hand = reach.samples;
  const Eigen::Vector3d from = catch_point + Eigen::Vector3d(3.0, 0.0, 0.4);
  for (double s = 0.0; s <= cue.arrival_s + 0.2; s += 0.02)
    t.ball.push_back({cue.go_s + s, from + (catch_point - from) * (s / cue.arrival_s)});
  return t;
}

double seconds_to_answer(const std::vector<RecordedTrial>& trials, const AnalysisParams& params,
                         TrialAnalysisCache* cache, std::size_t& json_bytes) {
  const auto started = std::chrono::steady_clock::now();
  const auto json = server::experiments::analysis_json(server::experiments::analyze_study(trials, params, cache), params);
  json_bytes = json.dump().size();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
}

}  // namespace

int main(int argc, char** argv) try {
  long long trials_n = 300;
  long long seed = 1;
  long long repeats = 3;
  benchmarks::parse_flags(argc, argv,
                          "bench_analyses [--trials N (300)] [--seed S (1)] [--repeats R (3)]\n"
                          "A study's intent analyses from nothing, with every trial kept, and after one more "
                          "trial, at 60 Hz and 1 kHz targets; JSON lines.",
                          {{"--trials", &trials_n, 2}, {"--seed", &seed, 0}, {"--repeats", &repeats, 1}});
  const AnalysisParams params;
  for (const double rate_hz : {60.0, 1000.0}) {
    std::mt19937_64 rng(static_cast<std::uint64_t>(seed));
    std::vector<RecordedTrial> trials;
    for (long long i = 1; i <= trials_n; ++i) trials.push_back(make_trial(i, rate_hz, rng));
    const RecordedTrial extra = make_trial(trials_n + 1, rate_hz, rng);
    std::vector<double> cold, kept, one_more;
    std::size_t bytes = 0;
    std::uint64_t reused = 0, analysed = 0;
    for (long long r = 0; r < repeats; ++r) {
      TrialAnalysisCache cache;
      cold.push_back(seconds_to_answer(trials, params, &cache, bytes));
      kept.push_back(seconds_to_answer(trials, params, &cache, bytes));
      std::vector<RecordedTrial> more = trials;
      more.push_back(extra);
      const std::uint64_t hits = cache.hits(), misses = cache.misses();
      one_more.push_back(seconds_to_answer(more, params, &cache, bytes));
      reused = cache.hits() - hits;
      analysed = cache.misses() - misses;
    }
    std::printf(
        "{\"bench\":\"analyses\",\"rate_hz\":%.0f,\"trials\":%lld,\"repeats\":%lld,\"cold_s\":%.3f,"
        "\"all_kept_s\":%.3f,\"one_more_trial_s\":%.3f,\"one_more_reused\":%llu,\"one_more_analysed\":%llu,"
        "\"answer_bytes\":%zu}\n",
        rate_hz, trials_n, repeats, benchmarks::percentile(cold, 0.5), benchmarks::percentile(kept, 0.5),
        benchmarks::percentile(one_more, 0.5), static_cast<unsigned long long>(reused),
        static_cast<unsigned long long>(analysed), bytes);
    std::fflush(stdout);
  }
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "bench_analyses: %s\n", e.what());
  return 2;
}
