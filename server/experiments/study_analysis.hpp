#pragma once

// The thesis's analyses of operator intent over a study's recorded catching
// trials (§4.4–4.7; docs/analyses.md), from each trial's analysis
// (intent_analysis.hpp): Table 4.1 per subject, K and R per system, the
// proportion of predictions outside 6 cm before impact and the prediction
// time gain (Fig. 4.14), the median deviation of the prediction and of the
// hand from the catch position (Fig. 4.15), the classification against every
// trial's ball path (Fig. 4.16), the extrapolation errors (Figs. 4.17–4.18)
// and the catch rates (Tables 4.2–4.3). Pure functions, as the per-trial
// analyses are.

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "server/experiments/intent_analysis.hpp"

namespace leadtime::server::experiments {

struct Stats {
  std::size_t n = 0;
  double mean = 0.0;
  double sd = 0.0;  // sample standard deviation (n − 1); 0 for n < 2
};
[[nodiscard]] Stats stats_of(const std::vector<double>& values) noexcept;
// Linear interpolation between order statistics; p in [0, 1]; values non-empty.
[[nodiscard]] double quantile(std::vector<double> values, double p);

struct Rate {
  std::size_t caught = 0;
  std::size_t throws = 0;
};

// Table 4.1's row.
struct SubjectMotion {
  std::string subject_code;
  bool total = false;  // the row over all subjects
  Stats duration_s;
  Stats extent_m;
  Rate catches;
};

struct SystemSummary {
  std::string system;
  bool total = false;  // the row over all systems
  Stats k_peak;
  Stats k_detection;
  double k_peak_above_25 = 0.0;  // share of K at the first prediction > 0.25
  double k_peak_above_50 = 0.0;
  Stats r;
  Rate catches;
};

// Figs. 4.14–4.15: one point of the time axis.
struct OutsidePoint {
  double before_impact_s = 0.0;
  std::size_t trials = 0;  // with samples that far back
  std::size_t outside_predicted = 0;
  std::size_t outside_hand = 0;
  double median_predicted_m = 0.0;  // Fig. 4.15: the median deviation from the catch position (trials > 0)
  double median_hand_m = 0.0;
};

// Fig. 4.16: one (time, threshold) cell.
struct ClassificationCell {
  double threshold_m = 0.0;
  std::size_t false_positives = 0;  // another trial's ball path within the threshold
  std::size_t other_pairs = 0;
  std::size_t false_negatives = 0;  // the trial's own ball path beyond the threshold
  std::size_t own = 0;
};
struct ClassificationCurve {
  double before_impact_s = 0.0;
  std::vector<ClassificationCell> cells;
};

// Figs. 4.17–4.18: means over trials at one α.
struct AlphaMeans {
  double alpha = 0.0;
  std::size_t trials = 0;
  std::size_t mj_trials = 0;  // with an MJ prediction by then
  double mj_m = 0.0, zeroth_m = 0.0, first_m = 0.0, second_m = 0.0;
};

struct StudyAnalysis {
  std::vector<TrialAnalysis> trials;
  std::vector<SubjectMotion> table_4_1;  // first-MJ duration and extent per subject, then the total
  std::vector<SystemSummary> systems;    // K, R, catches per system, then the total
  std::vector<OutsidePoint> fig_4_14;    // with Fig. 4.15's medians
  std::vector<double> time_gains_s;      // per trial with both times (Fig. 4.14's gain)
  std::vector<ClassificationCurve> fig_4_16;
  // Fig. 4.17 per subject (to the first MJ's end), Fig. 4.18 per system (to the catch position), each
  // in the order first seen; Fig. 4.18's last entry is over all trials, keyed "" .
  std::vector<std::pair<std::string, std::vector<AlphaMeans>>> fig_4_17;
  std::vector<std::pair<std::string, std::vector<AlphaMeans>>> fig_4_18;
  // Tables 4.2–4.3: per system, and per subject × system ({subject, system}).
  std::vector<std::pair<std::string, Rate>> catch_by_system;
  std::vector<std::pair<std::pair<std::string, std::string>, Rate>> catch_by_subject_system;
};

// The analyses of trials already analysed, by trial id, for one set of
// parameters (analysis_worker.hpp keeps one across requests). An entry is
// used only while its trial's recording is as it was when analysed — the
// same subject, system, outcome, input, numbers of samples and last samples —
// so a trial recorded further or redone is analysed again. Past `limit`
// trials it starts again empty.
class TrialAnalysisCache {
 public:
  explicit TrialAnalysisCache(std::size_t limit = 20000) : limit_(limit) {}
  [[nodiscard]] const TrialAnalysis* find(const RecordedTrial& trial) const;
  void store(const RecordedTrial& trial, const TrialAnalysis& analysis);
  [[nodiscard]] std::size_t size() const noexcept { return entries_.size(); }
  [[nodiscard]] std::uint64_t hits() const noexcept { return hits_; }
  [[nodiscard]] std::uint64_t misses() const noexcept { return misses_; }

  // Which of its recording a cached analysis was made from.
  struct Recording {
    std::int64_t subject_id = 0;
    std::string system;
    std::optional<bool> caught;
    bool xr_input = false;
    std::size_t hand_samples = 0;
    std::size_t ball_points = 0;
    double last_hand_s = 0.0;
    Eigen::Vector3d last_hand_m = Eigen::Vector3d::Zero();
    double last_ball_s = 0.0;
    bool operator==(const Recording&) const = default;
  };

 private:
  struct Entry {
    Recording recording;
    TrialAnalysis analysis;
  };
  std::size_t limit_;
  std::unordered_map<std::int64_t, Entry> entries_;
  mutable std::uint64_t hits_ = 0;
  mutable std::uint64_t misses_ = 0;
};

// `cache`, when given, supplies the analyses of trials it holds and keeps
// those it did not.
[[nodiscard]] StudyAnalysis analyze_study(const std::vector<RecordedTrial>& trials, const AnalysisParams& params,
                                          TrialAnalysisCache* cache = nullptr);

}  // namespace leadtime::server::experiments
