#pragma once

// One direction of a link through which a program's datagrams go: straight
// on, or, with a profile, through the in-process link emulator
// (link_emulator.hpp), which holds each one for its emulated delay and loses,
// duplicates or reorders them as the profile says. The programs use it for
// what they send (leadtime-server, leadtime-agent) and for what the server
// receives (an agent that cannot emulate its own side).

#include <chrono>
#include <memory>
#include <optional>
#include <span>
#include <utility>

#include "shared/link/link_emulator.hpp"
#include "shared/link/link_profile.hpp"

namespace leadtime::link {

class EmulatedPath {
 public:
  explicit EmulatedPath(const std::optional<LinkProfile>& profile)
      : emulator_(profile ? std::make_unique<LinkEmulator>(*profile) : nullptr) {}

  // Hands `bytes` on to deliver(span) now, or to the emulator to deliver later.
  template <class Deliver>
  void pass(std::chrono::nanoseconds now, std::span<const std::byte> bytes, Deliver&& deliver) {
    if (emulator_) {
      emulator_->submit(now, bytes);
    } else {
      deliver(bytes);
    }
  }
  // What the emulator holds and is due by `now`, to deliver(span).
  template <class Deliver>
  void deliver_due(std::chrono::nanoseconds now, Deliver&& deliver) {
    if (emulator_) emulator_->deliver_due(now, std::forward<Deliver>(deliver));
  }

  [[nodiscard]] const LinkEmulator* emulator() const noexcept { return emulator_.get(); }

 private:
  std::unique_ptr<LinkEmulator> emulator_;
};

}  // namespace leadtime::link
