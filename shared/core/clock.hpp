#pragma once

#include <atomic>
#include <chrono>

namespace leadtime {

// Time as both programs put it on the wire: nanoseconds since the Unix epoch.
// The session core asks an injected clock, so tests can run it on virtual time.
class Clock {
 public:
  virtual ~Clock() = default;
  [[nodiscard]] virtual std::chrono::nanoseconds now() const noexcept = 0;
};

// Wall-clock time of this host.
class SystemClock final : public Clock {
 public:
  [[nodiscard]] std::chrono::nanoseconds now() const noexcept override;
};

// A clock that only moves when told to; safe to read from any thread.
class VirtualClock final : public Clock {
 public:
  explicit VirtualClock(std::chrono::nanoseconds start = std::chrono::nanoseconds{0}) noexcept;
  [[nodiscard]] std::chrono::nanoseconds now() const noexcept override;
  void advance(std::chrono::nanoseconds step) noexcept;
  void set(std::chrono::nanoseconds t) noexcept;

 private:
  std::atomic<std::chrono::nanoseconds::rep> now_ns_;
};

}  // namespace leadtime
