#pragma once

// One direction of an emulated UDP link, in process (the kernel here has no
// netem qdisc). The sender hands each datagram to submit(); its event loop
// sleeps until next_delivery_time(), calls deliver_due() and puts what comes
// out on the real socket (or, in a virtual-clock test, into the receiver).
//
// Deterministic: the same profile, seed and calls give the same deliveries on
// every platform, because the random numbers are std::mt19937_64 (specified
// bit for bit by the standard) turned into uniforms, normals and Pareto
// samples here rather than by std:: distributions (which differ between
// standard libraries). Loss, delay, reorder and duplicate decisions draw from
// separate streams, one draw each per datagram whether it is kept or not, and
// duplicates take their delays from a fifth: with the same seed, changing one
// setting leaves the other effects on every datagram as they were, so two
// profiles can be compared under the same network weather.
//
// Owned by one thread; nothing allocates after construction.

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <random>
#include <span>
#include <type_traits>
#include <vector>

#include "shared/link/link_profile.hpp"
#include "shared/protocol/wire.hpp"

namespace leadtime::link {

struct LinkStatistics {
  std::uint64_t submitted = 0;           // datagrams given to submit()
  std::uint64_t lost = 0;                // dropped by the loss model
  std::uint64_t duplicated = 0;          // submitted datagrams that got a second copy
  std::uint64_t reordered = 0;           // copies held back by reorder_delay
  std::uint64_t delivered = 0;           // copies handed out by deliver_due()
  std::uint64_t dropped_queue_full = 0;  // copies refused: queue_limit copies were in flight
  std::uint64_t dropped_oversized = 0;   // datagrams longer than max_datagram_size

  bool operator==(const LinkStatistics&) const = default;
};

class LinkEmulator {
 public:
  // 60 s (LinkProfile::max_time) of 50 Hz traffic is 3000 datagrams in flight;
  // the rest leaves room for jitter and duplicates.
  static constexpr std::size_t queue_limit = 4096;
  static constexpr std::size_t max_datagram_size = wire::max_datagram_size;
  // Sampled delays are clamped to this, so a far Pareto tail stays in range.
  static constexpr std::chrono::nanoseconds max_sampled_delay = std::chrono::hours{1};

  // Throws leadtime::Error if the profile is invalid (see LinkProfile::validate).
  explicit LinkEmulator(const LinkProfile& profile);

  // Copies the datagram (the caller may reuse its buffer) and decides whether
  // it is lost, duplicated and when each copy is due: never before `now`.
  void submit(std::chrono::nanoseconds now, std::span<const std::byte> datagram) noexcept;

  // Calls f(bytes) — or f(bytes, due_time) if f takes both — for every copy
  // due at or before `now`, in order of due time (equal times in submission
  // order). The bytes stay valid during the call only. f may call submit();
  // it must not call deliver_due(). Returns the number delivered.
  template <class F>
  std::size_t deliver_due(std::chrono::nanoseconds now, F&& f);

  // When the next copy is due; nothing when none is in flight.
  [[nodiscard]] std::optional<std::chrono::nanoseconds> next_delivery_time() const noexcept;
  [[nodiscard]] std::size_t in_flight() const noexcept { return heap_.size(); }
  [[nodiscard]] const LinkStatistics& statistics() const noexcept { return stats_; }
  [[nodiscard]] const LinkProfile& profile() const noexcept { return profile_; }

 private:
  struct Pending {
    std::chrono::nanoseconds due{0};
    std::uint64_t order = 0;  // ties on `due` go in submission order
    std::uint32_t slot = 0;
    std::uint32_t size = 0;
  };

  // Gives the slot back even if the callback throws.
  class SlotReturn {
   public:
    SlotReturn(LinkEmulator& e, std::uint32_t slot) noexcept : emulator_(e), slot_(slot) {}
    ~SlotReturn() { emulator_.free_slots_.push_back(slot_); }  // capacity reserved: never allocates
    SlotReturn(const SlotReturn&) = delete;
    SlotReturn& operator=(const SlotReturn&) = delete;

   private:
    LinkEmulator& emulator_;
    std::uint32_t slot_;
  };

  [[nodiscard]] bool lose_next() noexcept;
  [[nodiscard]] std::chrono::nanoseconds sample_delay(std::mt19937_64& rng) noexcept;
  void store(std::chrono::nanoseconds now, std::chrono::nanoseconds delay, bool held_back,
             std::span<const std::byte> datagram) noexcept;
  [[nodiscard]] std::optional<Pending> take_due(std::chrono::nanoseconds now) noexcept;
  [[nodiscard]] std::span<const std::byte> bytes_of(const Pending& p) const noexcept {
    return {storage_.get() + static_cast<std::size_t>(p.slot) * max_datagram_size, p.size};
  }

  LinkProfile profile_;
  double pareto_scale_ns_ = 0.0;           // Lomax scale λ giving standard deviation `jitter`
  double pareto_mean_ns_ = 0.0;            // λ / (α − 1), subtracted so jitter has mean 0
  std::unique_ptr<std::byte[]> storage_;   // queue_limit slots of max_datagram_size bytes
  std::vector<Pending> heap_;              // min-heap on (due, order); capacity queue_limit
  std::vector<std::uint32_t> free_slots_;  // capacity queue_limit
  std::mt19937_64 loss_rng_;
  std::mt19937_64 delay_rng_;
  std::mt19937_64 reorder_rng_;
  std::mt19937_64 duplicate_rng_;
  std::mt19937_64 copy_rng_;  // delays of duplicates
  bool bad_state_ = false;    // Gilbert–Elliott chain state
  std::uint64_t next_order_ = 0;
  LinkStatistics stats_;
};

template <class F>
std::size_t LinkEmulator::deliver_due(std::chrono::nanoseconds now, F&& f) {
  std::size_t count = 0;
  while (const auto p = take_due(now)) {
    const SlotReturn give_back(*this, p->slot);
    if constexpr (std::is_invocable_v<F&, std::span<const std::byte>, std::chrono::nanoseconds>) {
      f(bytes_of(*p), p->due);
    } else {
      f(bytes_of(*p));
    }
    ++count;
  }
  return count;
}

}  // namespace leadtime::link
