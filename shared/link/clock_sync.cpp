#include "shared/link/clock_sync.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace leadtime::link {

using std::chrono::nanoseconds;

bool ClockSync::add(const TimeExchange& e, nanoseconds now) noexcept {
  const nanoseconds rtt = e.round_trip();
  if (rtt < nanoseconds{0}) {
    ++refused_;
    return false;
  }
  if (!ring_.empty()) {
    jitter_sum_ += nanoseconds{std::llabs((rtt - previous_rtt_).count())};
    ++jitter_count_;
    // A running mean over about the window, so old links do not dominate.
    if (jitter_count_ > window) {
      jitter_sum_ -= jitter_sum_ / static_cast<long>(jitter_count_);
      --jitter_count_;
    }
  }
  previous_rtt_ = rtt;

  // The true offset lies within this exchange's offset ± half its round trip.
  // One that places the agent far from the applied offset is held back until
  // enough in a row agree: then the agent's clock was stepped, and so is ours.
  bool step = false;
  if (!ring_.empty()) {
    const auto distance = std::llabs((e.offset() - offset_).count()) - rtt.count() / 2;
    if (distance > nanoseconds{step_threshold}.count()) {
      if (++outliers_in_a_row_ < step_confirmations) return false;
      step = true;
      ring_.clear();
    }
    outliers_in_a_row_ = 0;
  }
  ring_.push(e);
  const std::size_t count = ring_.size();

  // Quick exchanges queued least, so their offsets are the least disturbed
  // (age counts against them); but where jitter is symmetric, each offset is
  // off by half its own asymmetry however quick, so average the quicker half.
  const auto score = [&](const TimeExchange& x) {
    return static_cast<double>(x.round_trip().count()) +
           age_penalty * static_cast<double>(std::max(nanoseconds{0}, now - x.reply_received).count());
  };
  std::array<std::pair<double, std::size_t>, window> ranked{};
  for (std::size_t i = 0; i < count; ++i) ranked[i] = {score(ring_[i]), i};
  const std::size_t used = (count + 1) / 2;
  std::partial_sort(ranked.begin(), ranked.begin() + static_cast<std::ptrdiff_t>(used),
                    ranked.begin() + static_cast<std::ptrdiff_t>(count));
  // Offsets are near each other: sum their differences from the first, exactly.
  const nanoseconds base = ring_[ranked[0].second].offset();
  nanoseconds::rep sum = 0;
  for (std::size_t k = 0; k < used; ++k) sum += (ring_[ranked[k].second].offset() - base).count();
  estimate_ = base + nanoseconds{sum / static_cast<nanoseconds::rep>(used)};

  if (count <= settle_exchanges || step) {
    offset_ = estimate_;
  } else {
    const nanoseconds error = estimate_ - offset_;
    {
      const double elapsed_s = std::chrono::duration<double>(now - last_update_).count();
      const auto max_change = static_cast<nanoseconds::rep>(std::max(0.0, elapsed_s) * max_slew * 1e9);
      offset_ += nanoseconds{std::clamp(error.count(), -max_change, max_change)};
    }
  }
  last_update_ = now;
  return true;
}

RoundTripStats ClockSync::round_trips() const noexcept {
  RoundTripStats s;
  const std::size_t count = ring_.size();
  s.samples = count;
  if (count == 0) return s;
  std::array<nanoseconds::rep, window> rtts{};
  for (std::size_t i = 0; i < count; ++i) rtts[i] = ring_[i].round_trip().count();
  std::sort(rtts.begin(), rtts.begin() + static_cast<std::ptrdiff_t>(count));
  // Nearest-rank percentiles.
  const auto rank = [&](double p) {
    const auto k = static_cast<std::size_t>(std::max(1.0, std::ceil(p * static_cast<double>(count))));
    return nanoseconds{rtts[std::min(k, count) - 1]};
  };
  s.latest = previous_rtt_;
  s.min = nanoseconds{rtts[0]};
  s.p50 = rank(0.50);
  s.p95 = rank(0.95);
  s.p99 = rank(0.99);
  s.jitter = jitter_count_ > 0 ? jitter_sum_ / static_cast<long>(jitter_count_) : nanoseconds{0};
  return s;
}

}  // namespace leadtime::link
