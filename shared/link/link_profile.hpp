#pragma once

// How one direction of an emulated link treats datagrams (issue 3, "Link
// emulation"): constant delay, jitter, loss (independent or bursty), reordering
// and duplication, all drawn from one seed. Read once at the configuration
// boundary, from a compact flag string or a JSON object; to_string() gives the
// flag form back, for logs and provenance.
//
// Flag form: an optional preset name first, then key=value overrides, e.g.
//   "intercontinental"
//   "geostationary,seed=3"
//   "delay=150ms,jitter=30ms,jitter_dist=normal,loss=0.02,reorder=0.01,duplicate=0.001,seed=7"
// Keys: delay, jitter, reorder_delay (times with a unit: ns, us, ms or s),
// jitter_dist (none | normal | pareto), jitter_tail (pareto's tail index),
// loss (independent), loss_burst (with loss: bursty loss of that mean burst
// length), ge_good_to_bad, ge_bad_to_good, ge_loss_good, ge_loss_bad (explicit
// Gilbert–Elliott), reorder, duplicate (probabilities), seed, preset.
// JSON form: an object with the same keys, times as numbers named delay_ms,
// jitter_ms, reorder_delay_ms; or a string in the flag form.
//
// Override rules: loss= replaces the preset's loss model; ge_* keys edit the
// preset's Gilbert–Elliott chain (or start one); jitter= on a profile without
// jitter makes it normal; jitter_dist=none removes jitter.

#include <chrono>
#include <cstdint>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace leadtime::link {

enum class JitterDistribution : std::uint8_t {
  none,    // every datagram takes exactly `delay`
  normal,  // delay + N(0, jitter²), clamped at 0
  // delay + (X − mean X) with X shifted-Pareto (Lomax) of tail index α, scaled
  // so its standard deviation is `jitter`: most datagrams come a little early,
  // a few very late (P(X > x) falls as x^-α). Never earlier than
  // delay − jitter·√((α−2)/α), and clamped at 0.
  pareto,
};

[[nodiscard]] std::string_view to_string(JitterDistribution d) noexcept;

// Bursty loss as a two-state Markov chain stepped once per datagram: a datagram
// is lost with the loss probability of the current state, then the chain moves.
struct GilbertElliott {
  double p_good_to_bad = 0.0;
  double p_bad_to_good = 0.0;
  double p_loss_good = 0.0;
  double p_loss_bad = 1.0;

  // The Gilbert special case (nothing lost in good, everything in bad) with
  // the given long-run loss rate and mean run of consecutive losses
  // [datagrams]. Throws leadtime::Error naming `loss` or `loss_burst`.
  [[nodiscard]] static GilbertElliott from_average_loss(double average_loss, double mean_burst_length);

  // Long-run fraction lost, from the chain's stationary distribution.
  [[nodiscard]] double average_loss() const noexcept;
  // Mean run of consecutive losses [datagrams]: P(lost) / P(lost, next kept).
  [[nodiscard]] double mean_burst_length() const noexcept;

  bool operator==(const GilbertElliott&) const = default;
};

struct LinkProfile {
  // Bound on delay, jitter and reorder_delay: longer is a typo, not a link.
  static constexpr std::chrono::nanoseconds max_time = std::chrono::seconds{60};
  static constexpr double default_jitter_tail_index = 3.0;
  static constexpr double max_jitter_tail_index = 1000.0;

  std::chrono::nanoseconds delay{0};
  std::chrono::nanoseconds jitter{0};  // standard deviation; 0 when jitter_distribution is none
  JitterDistribution jitter_distribution = JitterDistribution::none;
  // pareto only (elsewhere it stays at the default): above 2, so the standard
  // deviation exists; smaller means a heavier tail.
  double jitter_tail_index = default_jitter_tail_index;
  double loss_probability = 0.0;                // independent loss; 0 when bursty_loss is set
  std::optional<GilbertElliott> bursty_loss{};  // replaces loss_probability when set
  double reorder_probability = 0.0;
  // A reordered datagram is held this much longer than its sampled delay, so
  // whatever is sent within about this time after it overtakes it. 60 ms is
  // more than the 50 ms period of the slowest stream (20 Hz driving).
  std::chrono::nanoseconds reorder_delay{std::chrono::milliseconds{60}};
  double duplicate_probability = 0.0;  // the copy gets its own delay
  std::uint64_t seed = 1;

  // Throw leadtime::Error naming the field and the value at fault.
  [[nodiscard]] static LinkProfile preset(std::string_view name);
  [[nodiscard]] static LinkProfile parse(std::string_view spec);
  // `where` prefixes every message ("config 'x.json': link_emulation.to_agent: ").
  [[nodiscard]] static LinkProfile from_json(const nlohmann::json& value, std::string_view where = {});
  void validate() const;

  [[nodiscard]] static std::span<const std::string_view> preset_names() noexcept;

  // The explicit flag form (no preset name), every field that differs from
  // the default plus delay and seed; parse(to_string()) == *this.
  [[nodiscard]] std::string to_string() const;

  bool operator==(const LinkProfile&) const = default;
};

}  // namespace leadtime::link
