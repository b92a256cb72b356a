#include "shared/link/link_emulator.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>

#include "shared/core/splitmix.hpp"

namespace leadtime::link {
namespace {

using std::chrono::nanoseconds;

// Spreads one user seed into unrelated seeds for the separate streams.
std::uint64_t stream_seed(std::uint64_t seed, std::uint64_t stream) noexcept {
  return splitmix64(seed ^ splitmix64(stream));
}

// [0, 1) from the top 53 bits: exact in a double, identical everywhere.
double uniform(std::mt19937_64& rng) noexcept {
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

// Box–Muller from two uniforms; the first lies in (0, 1] so its log is finite.
// std::log and std::cos may differ in the last bit between C libraries, which
// rounding the delay to whole nanoseconds hides in all but rare ties.
double standard_normal(std::mt19937_64& rng) noexcept {
  const double u1 = static_cast<double>((rng() >> 11) + 1) * 0x1.0p-53;
  const double u2 = uniform(rng);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

bool later(const auto& a, const auto& b) noexcept {
  return a.due != b.due ? a.due > b.due : a.order > b.order;
}

}  // namespace

LinkEmulator::LinkEmulator(const LinkProfile& profile)
    : profile_(profile),
      loss_rng_(stream_seed(profile.seed, 1)),
      delay_rng_(stream_seed(profile.seed, 2)),
      reorder_rng_(stream_seed(profile.seed, 3)),
      duplicate_rng_(stream_seed(profile.seed, 4)),
      copy_rng_(stream_seed(profile.seed, 5)) {
  profile_.validate();
  if (profile_.jitter_distribution == JitterDistribution::pareto) {
    // Lomax(α, λ) has variance λ²α / ((α−1)²(α−2)) and mean λ / (α−1).
    const double a = profile_.jitter_tail_index;
    const double sigma_ns = static_cast<double>(profile_.jitter.count());
    pareto_scale_ns_ = sigma_ns * (a - 1.0) * std::sqrt((a - 2.0) / a);
    pareto_mean_ns_ = pareto_scale_ns_ / (a - 1.0);
  }
  if (profile_.bursty_loss) {
    // Start in the stationary distribution, so the loss rate holds from the first datagram.
    const GilbertElliott& g = *profile_.bursty_loss;
    bad_state_ = uniform(loss_rng_) < g.p_good_to_bad / (g.p_good_to_bad + g.p_bad_to_good);
  }
  // Uninitialised on purpose: slots are written before they are read.
  storage_ = std::make_unique_for_overwrite<std::byte[]>(queue_limit * max_datagram_size);
  heap_.reserve(queue_limit);
  free_slots_.reserve(queue_limit);
  for (std::size_t i = queue_limit; i > 0; --i) free_slots_.push_back(static_cast<std::uint32_t>(i - 1));
}

bool LinkEmulator::lose_next() noexcept {
  if (!profile_.bursty_loss) return uniform(loss_rng_) < profile_.loss_probability;
  const GilbertElliott& g = *profile_.bursty_loss;
  const bool lost = uniform(loss_rng_) < (bad_state_ ? g.p_loss_bad : g.p_loss_good);
  const double u = uniform(loss_rng_);
  bad_state_ = bad_state_ ? !(u < g.p_bad_to_good) : u < g.p_good_to_bad;
  return lost;
}

nanoseconds LinkEmulator::sample_delay(std::mt19937_64& rng) noexcept {
  double jitter_ns = 0.0;
  switch (profile_.jitter_distribution) {
    case JitterDistribution::none:
      return profile_.delay;  // exact, no round trip through double
    case JitterDistribution::normal:
      jitter_ns = static_cast<double>(profile_.jitter.count()) * standard_normal(rng);
      break;
    case JitterDistribution::pareto: {
      const double u = uniform(rng);
      const double x = pareto_scale_ns_ * (std::pow(1.0 - u, -1.0 / profile_.jitter_tail_index) - 1.0);
      jitter_ns = x - pareto_mean_ns_;
      break;
    }
  }
  const double ns = std::clamp(static_cast<double>(profile_.delay.count()) + jitter_ns, 0.0,
                               static_cast<double>(max_sampled_delay.count()));
  return nanoseconds{std::llround(ns)};
}

void LinkEmulator::submit(nanoseconds now, std::span<const std::byte> datagram) noexcept {
  ++stats_.submitted;
  if (datagram.size() > max_datagram_size) {
    ++stats_.dropped_oversized;
    return;
  }
  // Every datagram draws from each stream whether or not it is kept (see the header).
  const bool lost = lose_next();
  const nanoseconds delay = sample_delay(delay_rng_);
  const bool held_back = uniform(reorder_rng_) < profile_.reorder_probability;
  const bool twice = uniform(duplicate_rng_) < profile_.duplicate_probability;
  if (lost) {
    ++stats_.lost;
    return;
  }
  store(now, delay, held_back, datagram);
  if (twice) {
    ++stats_.duplicated;
    const nanoseconds copy_delay = sample_delay(copy_rng_);
    store(now, copy_delay, uniform(copy_rng_) < profile_.reorder_probability, datagram);
  }
}

void LinkEmulator::store(nanoseconds now, nanoseconds delay, bool held_back,
                         std::span<const std::byte> datagram) noexcept {
  if (held_back) {
    delay += profile_.reorder_delay;
    ++stats_.reordered;
  }
  // Saturate rather than overflow for callers whose clock starts near the end of time.
  const nanoseconds due = now > nanoseconds::max() - delay ? nanoseconds::max() : now + delay;
  if (free_slots_.empty()) {
    ++stats_.dropped_queue_full;
    return;
  }
  const std::uint32_t slot = free_slots_.back();
  free_slots_.pop_back();
  if (!datagram.empty()) {
    std::memcpy(storage_.get() + static_cast<std::size_t>(slot) * max_datagram_size, datagram.data(), datagram.size());
  }
  heap_.push_back(Pending{due, next_order_++, slot, static_cast<std::uint32_t>(datagram.size())});
  std::push_heap(heap_.begin(), heap_.end(), later<Pending, Pending>);
}

std::optional<LinkEmulator::Pending> LinkEmulator::take_due(nanoseconds now) noexcept {
  if (heap_.empty() || heap_.front().due > now) return std::nullopt;
  std::pop_heap(heap_.begin(), heap_.end(), later<Pending, Pending>);
  const Pending p = heap_.back();
  heap_.pop_back();
  ++stats_.delivered;
  return p;
}

std::optional<nanoseconds> LinkEmulator::next_delivery_time() const noexcept {
  if (heap_.empty()) return std::nullopt;
  return heap_.front().due;
}

}  // namespace leadtime::link
