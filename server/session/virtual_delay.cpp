#include "server/session/virtual_delay.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace leadtime::server {

using std::chrono::nanoseconds;

VirtualDelay::VirtualDelay(const ServerConfig& config) noexcept
    : adaptive_(config.adaptive_virtual_delay),
      margin_(config.virtual_delay_margin),
      min_(config.min_virtual_delay),
      max_(config.max_virtual_delay),
      max_rate_(config.max_virtual_delay_rate),
      current_(config.virtual_delay) {}

void VirtualDelay::adapt() noexcept {
  if (one_way_.size() < enough_samples) return;
  std::array<nanoseconds, one_way_window> sorted{};
  const std::size_t n = one_way_.copy_to(sorted.begin());
  const auto end = sorted.begin() + static_cast<std::ptrdiff_t>(n);
  // Nearest-rank 99th percentile: at most 1 % of commands take longer.
  const auto rank = static_cast<std::ptrdiff_t>(std::ceil(0.99 * static_cast<double>(n))) - 1;
  std::nth_element(sorted.begin(), sorted.begin() + rank, end);
  one_way_p99_ = sorted[static_cast<std::size_t>(rank)];
  if (!adaptive_) return;
  target_ = std::clamp(one_way_p99_ + margin_, min_, max_);
  // The first estimate is taken at once: no command has been sent yet.
  if (!settled_) {
    current_ = target_;
    settled_ = true;
  }
}

void VirtualDelay::slew(nanoseconds now) noexcept {
  const nanoseconds elapsed = now - last_slew_;
  last_slew_ = now;
  if (!adaptive_ || !settled_ || current_ == target_) return;
  const auto step = static_cast<nanoseconds::rep>(std::chrono::duration<double>(elapsed).count() * max_rate_ * 1e9);
  current_ += nanoseconds{std::clamp((target_ - current_).count(), -step, step)};
}

}  // namespace leadtime::server
