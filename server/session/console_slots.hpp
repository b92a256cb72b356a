#pragma once

// Who watches a session: its consoles' slots (docs/sessions.md#consoles).
// An operator's console (joined with the join token, or in an open practice
// room) and an observer's (no token) are counted apart, so observers, who
// need nothing to join, can never take the operator's place; observers also
// have a limit per client address. Every refusal is counted by the limit it
// met, and so is every console closed for not reading its frames. The
// haptic bridge is not a console: it has its own one slot
// (Session::attach_bridge).

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "server/session/room.hpp"
#include "server/session/state_sink.hpp"

namespace leadtime::server {

enum class ConsoleRole : std::uint8_t { operator_console, observer };

struct ConsoleLimits {
  std::size_t operators = 8;              // operator consoles of one session
  std::size_t observers = 32;             // observers of one session
  std::size_t observers_per_address = 8;  // observers of one session from one client address
};

// The consoles now, and what was refused or closed since the session started.
struct ConsoleCounts {
  std::size_t operators = 0;
  std::size_t observers = 0;
  std::uint64_t refused_operators = 0;
  std::uint64_t refused_observers_per_session = 0;
  std::uint64_t refused_observers_per_address = 0;
  std::uint64_t closed_slow = 0;  // stopped reading its frames: closed
};

class ConsoleSlots {
 public:
  explicit ConsoleSlots(ConsoleLimits limits) : limits_(limits) {}

  // Takes `sink` into a slot of its role, or refuses it (Refused::too_many)
  // naming the limit; `session_id` is for that message.
  [[nodiscard]] Admission add(const std::shared_ptr<StateSink>& sink, ConsoleRole role, const std::string& address,
                              std::int64_t session_id);
  void count_slow_close() noexcept { ++counts_.closed_slow; }

  // Calls f(StateSink&) for every console still there; forgets the gone ones.
  template <typename F>
  void for_each(F&& f) {
    drop_gone();
    for (const auto& s : slots_) {
      if (const auto sink = s.sink.lock()) f(*sink);
    }
  }
  // Calls f(StateSink&) for every console of `role` and forgets them (their way in was revoked).
  template <typename F>
  void remove_role(ConsoleRole role, F&& f) {
    std::vector<std::shared_ptr<StateSink>> gone;
    std::erase_if(slots_, [&](const Slot& s) {
      if (s.role != role) return false;
      if (auto sink = s.sink.lock()) gone.push_back(std::move(sink));
      return true;
    });
    for (const auto& sink : gone) f(*sink);
  }
  // Forgets every console (the session ended).
  void clear() noexcept { slots_.clear(); }
  [[nodiscard]] bool empty() {
    drop_gone();
    return slots_.empty();
  }

  [[nodiscard]] ConsoleCounts counts();
  // Operator consoles there now.
  [[nodiscard]] std::size_t operators();
  [[nodiscard]] const ConsoleLimits& limits() const noexcept { return limits_; }

 private:
  struct Slot {
    std::weak_ptr<StateSink> sink;
    ConsoleRole role = ConsoleRole::observer;
    std::string address;
  };
  void drop_gone();

  ConsoleLimits limits_;
  std::vector<Slot> slots_;
  ConsoleCounts counts_;  // the refusals and closes; the present counts are made by counts()
};

}  // namespace leadtime::server
