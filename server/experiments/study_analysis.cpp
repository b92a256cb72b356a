#include "server/experiments/study_analysis.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <span>

#include "shared/core/error.hpp"

namespace leadtime::server::experiments {

Stats stats_of(const std::vector<double>& values) noexcept {
  Stats s;
  s.n = values.size();
  if (s.n == 0) return s;
  for (const double v : values) s.mean += v;
  s.mean /= static_cast<double>(s.n);
  if (s.n < 2) return s;
  double sum2 = 0.0;
  for (const double v : values) sum2 += (v - s.mean) * (v - s.mean);
  s.sd = std::sqrt(sum2 / static_cast<double>(s.n - 1));
  return s;
}

double quantile(std::vector<double> values, double p) {
  if (values.empty()) throw Error("quantile of no values");
  std::sort(values.begin(), values.end());
  const double at = std::clamp(p, 0.0, 1.0) * static_cast<double>(values.size() - 1);
  const auto i = static_cast<std::size_t>(std::floor(at));
  const std::size_t j = std::min(i + 1, values.size() - 1);
  return values[i] + (at - static_cast<double>(i)) * (values[j] - values[i]);
}

namespace {

// Keys in the order first seen.
template <typename T>
T& slot(std::vector<std::pair<std::string, T>>& list, const std::string& key) {
  for (auto& [k, v] : list)
    if (k == key) return v;
  list.emplace_back(key, T{});
  return list.back().second;
}

void count(Rate& r, bool caught) {
  ++r.throws;
  if (caught) ++r.caught;
}

std::vector<AlphaMeans> alpha_means(const std::vector<const TrialAnalysis*>& trials, const AnalysisParams& params,
                                    bool to_impact) {
  std::vector<AlphaMeans> out;
  for (std::size_t i = 0; i < params.alphas.size(); ++i) {
    AlphaMeans m;
    m.alpha = params.alphas[i];
    for (const TrialAnalysis* t : trials) {
      if (t->alpha_errors.size() <= i) continue;
      const intent::ExtrapolationErrors& e = to_impact ? t->alpha_errors[i].to_impact : t->alpha_errors[i].to_first_end;
      ++m.trials;
      m.zeroth_m += e.zeroth_m;
      m.first_m += e.first_m;
      m.second_m += e.second_m;
      if (e.mj_available) {
        ++m.mj_trials;
        m.mj_m += e.mj_m;
      }
    }
    if (m.trials > 0) {
      const auto n = static_cast<double>(m.trials);
      m.zeroth_m /= n;
      m.first_m /= n;
      m.second_m /= n;
    }
    if (m.mj_trials > 0) m.mj_m /= static_cast<double>(m.mj_trials);
    out.push_back(m);
  }
  return out;
}

SystemSummary summarize(const std::string& system, const std::vector<const TrialAnalysis*>& trials, bool total) {
  SystemSummary s;
  s.system = system;
  s.total = total;
  std::vector<double> k_peak, k_detection, r;
  std::size_t above_25 = 0, above_50 = 0;
  for (const TrialAnalysis* t : trials) {
    if (t->caught) count(s.catches, *t->caught);
    if (t->k_peak && t->k_peak->k) {
      k_peak.push_back(*t->k_peak->k);
      above_25 += *t->k_peak->k > 0.25 ? 1 : 0;
      above_50 += *t->k_peak->k > 0.50 ? 1 : 0;
    }
    if (t->k_detection && t->k_detection->k) k_detection.push_back(*t->k_detection->k);
    if (t->r) r.push_back(*t->r);
  }
  s.k_peak = stats_of(k_peak);
  s.k_detection = stats_of(k_detection);
  s.r = stats_of(r);
  if (!k_peak.empty()) {
    s.k_peak_above_25 = static_cast<double>(above_25) / static_cast<double>(k_peak.size());
    s.k_peak_above_50 = static_cast<double>(above_50) / static_cast<double>(k_peak.size());
  }
  return s;
}

SubjectMotion motion_of(const std::string& code, const std::vector<const TrialAnalysis*>& trials, bool total) {
  SubjectMotion m;
  m.subject_code = code;
  m.total = total;
  std::vector<double> durations, extents;
  for (const TrialAnalysis* t : trials) {
    if (t->caught) count(m.catches, *t->caught);
    if (!t->first) continue;
    durations.push_back(t->first->duration_s());
    extents.push_back(t->first->extent_m());
  }
  m.duration_s = stats_of(durations);
  m.extent_m = stats_of(extents);
  return m;
}

std::vector<ClassificationCurve> classify(const std::vector<RecordedTrial>& recorded,
                                          const std::vector<TrialAnalysis>& analyses, const AnalysisParams& params) {
  std::vector<std::size_t> eligible;
  for (std::size_t i = 0; i < analyses.size(); ++i)
    if (analyses[i].skipped.empty()) eligible.push_back(i);
  const auto thresholds = static_cast<std::size_t>(std::lround(params.threshold_max_m / params.threshold_step_m));
  const double largest_threshold_m = static_cast<double>(thresholds) * params.threshold_step_m;
  // Each ball path's segments in runs of 8, with the bounding box of each
  // run: a run whose box is farther from the point than every threshold (or
  // than a segment already measured) cannot hold the nearest point within
  // them, so it is not measured; a distance beyond every threshold counts as
  // beyond them all. Most runs of a 3 m path are far from the catching
  // window the predictions lie in, so most segments are never measured.
  constexpr std::size_t run_segments = 8;
  struct Run {
    std::size_t first = 0;  // segments first … first + run_segments − 1 (ending at point first + run_segments)
    Eigen::Vector3d lo, hi;
  };
  std::vector<std::vector<Run>> runs(recorded.size());
  for (const std::size_t j : eligible) {
    const auto& ball = recorded[j].ball;
    for (std::size_t first = 0; first + 1 < ball.size(); first += run_segments) {
      Run r{first, ball[first].position_m, ball[first].position_m};
      for (std::size_t k = first + 1; k <= std::min(first + run_segments, ball.size() - 1); ++k) {
        r.lo = r.lo.cwiseMin(ball[k].position_m);
        r.hi = r.hi.cwiseMax(ball[k].position_m);
      }
      runs[j].push_back(r);
    }
  }
  const auto distance = [&](std::size_t j, const Eigen::Vector3d& p) {
    const auto& ball = recorded[j].ball;
    double best = std::numeric_limits<double>::infinity();
    for (const Run& r : runs[j]) {
      const double to_box = (r.lo - p).cwiseMax(p - r.hi).cwiseMax(0.0).norm();
      if (to_box > std::min(best, largest_threshold_m)) continue;
      const std::size_t last = std::min(r.first + run_segments, ball.size() - 1);
      best = std::min(best, distance_to_path(std::span(ball).subspan(r.first, last - r.first + 1), p));
    }
    return best <= largest_threshold_m ? best : std::numeric_limits<double>::infinity();
  };
  std::vector<ClassificationCurve> out;
  for (std::size_t c = 0; c < params.classification_times_s.size(); ++c) {
    ClassificationCurve curve;
    curve.before_impact_s = params.classification_times_s[c];
    // Distances from each trial's endpoint then to its own and every other ball path.
    std::vector<double> own, other;
    for (const std::size_t i : eligible) {
      const auto& e = analyses[i].endpoint_before_impact[c];
      if (!e) continue;
      for (const std::size_t j : eligible) {
        const double d = distance(j, *e);
        (i == j ? own : other).push_back(d);
      }
    }
    for (std::size_t k = 1; k <= thresholds; ++k) {
      ClassificationCell cell;
      cell.threshold_m = static_cast<double>(k) * params.threshold_step_m;
      cell.own = own.size();
      cell.other_pairs = other.size();
      for (const double d : own) cell.false_negatives += d > cell.threshold_m ? 1 : 0;
      for (const double d : other) cell.false_positives += d <= cell.threshold_m ? 1 : 0;
      curve.cells.push_back(cell);
    }
    out.push_back(std::move(curve));
  }
  return out;
}

}  // namespace

namespace {

TrialAnalysisCache::Recording recording_of(const RecordedTrial& t) {
  TrialAnalysisCache::Recording r;
  r.subject_id = t.subject_id;
  r.system = t.system;
  r.caught = t.caught;
  r.xr_input = t.xr_input;
  r.hand_samples = t.hand.size();
  r.ball_points = t.ball.size();
  if (!t.hand.empty()) {
    r.last_hand_s = t.hand.back().time_s;
    r.last_hand_m = t.hand.back().position_m;
  }
  if (!t.ball.empty()) r.last_ball_s = t.ball.back().time_s;
  return r;
}

}  // namespace

const TrialAnalysis* TrialAnalysisCache::find(const RecordedTrial& trial) const {
  const auto it = entries_.find(trial.trial_id);
  if (it == entries_.end() || !(it->second.recording == recording_of(trial))) {
    ++misses_;
    return nullptr;
  }
  ++hits_;
  return &it->second.analysis;
}

void TrialAnalysisCache::store(const RecordedTrial& trial, const TrialAnalysis& analysis) {
  if (entries_.size() >= limit_ && !entries_.contains(trial.trial_id)) entries_.clear();
  entries_.insert_or_assign(trial.trial_id, Entry{recording_of(trial), analysis});
}

StudyAnalysis analyze_study(const std::vector<RecordedTrial>& trials, const AnalysisParams& params,
                            TrialAnalysisCache* cache) {
  validate(params);
  StudyAnalysis out;
  out.trials.reserve(trials.size());
  for (const RecordedTrial& t : trials) {
    if (const TrialAnalysis* known = cache != nullptr ? cache->find(t) : nullptr) {
      out.trials.push_back(*known);
      continue;
    }
    out.trials.push_back(analyze_trial(t, params));
    if (cache != nullptr) cache->store(t, out.trials.back());
  }

  std::vector<std::pair<std::string, std::vector<const TrialAnalysis*>>> by_subject, by_system;
  std::vector<const TrialAnalysis*> all;
  for (const TrialAnalysis& a : out.trials) {
    if (a.caught) {
      count(slot(out.catch_by_system, a.system), *a.caught);
      bool found = false;
      for (auto& [key, rate] : out.catch_by_subject_system) {
        if (key.first == a.subject_code && key.second == a.system) {
          count(rate, *a.caught);
          found = true;
        }
      }
      if (!found) {
        out.catch_by_subject_system.push_back({{a.subject_code, a.system}, Rate{}});
        count(out.catch_by_subject_system.back().second, *a.caught);
      }
    }
    slot(by_subject, a.subject_code).push_back(&a);
    slot(by_system, a.system).push_back(&a);
    all.push_back(&a);
  }
  for (const auto& [code, list] : by_subject) out.table_4_1.push_back(motion_of(code, list, false));
  out.table_4_1.push_back(motion_of("", all, true));
  for (const auto& [system, list] : by_system) out.systems.push_back(summarize(system, list, false));
  out.systems.push_back(summarize("", all, true));

  // Figs. 4.14–4.15, over the trials the hand left the radius in.
  const auto steps = static_cast<std::size_t>(std::lround(params.before_impact_max_s / params.before_impact_step_s));
  out.fig_4_14.resize(steps + 1);
  std::vector<std::vector<double>> from_prediction(steps + 1), from_hand(steps + 1);
  for (std::size_t i = 0; i <= steps; ++i)
    out.fig_4_14[i].before_impact_s = static_cast<double>(i) * params.before_impact_step_s;
  for (const TrialAnalysis& a : out.trials) {
    if (!a.skipped.empty() || a.within_radius_throughout) continue;
    for (std::size_t i = 0; i <= steps && i < a.outside_predicted.size(); ++i) {
      if (!a.outside_predicted[i]) continue;
      ++out.fig_4_14[i].trials;
      out.fig_4_14[i].outside_predicted += *a.outside_predicted[i] ? 1 : 0;
      out.fig_4_14[i].outside_hand += *a.outside_hand[i] ? 1 : 0;
      from_prediction[i].push_back(*a.deviation_predicted_m[i]);
      from_hand[i].push_back(*a.deviation_hand_m[i]);
    }
    if (a.within_predicted_s && a.within_hand_s) out.time_gains_s.push_back(*a.within_predicted_s - *a.within_hand_s);
  }
  for (std::size_t i = 0; i <= steps; ++i) {
    if (from_prediction[i].empty()) continue;
    out.fig_4_14[i].median_predicted_m = quantile(std::move(from_prediction[i]), 0.5);
    out.fig_4_14[i].median_hand_m = quantile(std::move(from_hand[i]), 0.5);
  }
  out.fig_4_16 = classify(trials, out.trials, params);
  for (const auto& [code, list] : by_subject) out.fig_4_17.emplace_back(code, alpha_means(list, params, false));
  for (const auto& [system, list] : by_system) out.fig_4_18.emplace_back(system, alpha_means(list, params, true));
  out.fig_4_18.emplace_back("", alpha_means(all, params, true));
  return out;
}

}  // namespace leadtime::server::experiments
