#include "server/session/console_slots.hpp"

#include <algorithm>

namespace leadtime::server {

void ConsoleSlots::drop_gone() {
  std::erase_if(slots_, [](const Slot& s) { return s.sink.expired(); });
}

Admission ConsoleSlots::add(const std::shared_ptr<StateSink>& sink, ConsoleRole role, const std::string& address,
                            std::int64_t session_id) {
  drop_gone();
  const auto of_role = [&](ConsoleRole r) {
    return static_cast<std::size_t>(std::ranges::count_if(slots_, [&](const Slot& s) { return s.role == r; }));
  };
  const std::string session = "session " + std::to_string(session_id);
  if (role == ConsoleRole::operator_console) {
    if (of_role(ConsoleRole::operator_console) >= limits_.operators) {
      ++counts_.refused_operators;
      return Admission::refused(Refused::too_many, "too many operator consoles in " + session + " (" +
                                                       std::to_string(limits_.operators) + ")");
    }
  } else {
    if (of_role(ConsoleRole::observer) >= limits_.observers) {
      ++counts_.refused_observers_per_session;
      return Admission::refused(Refused::too_many,
                                "too many observers in " + session + " (" + std::to_string(limits_.observers) + ")");
    }
    const auto from_address = std::ranges::count_if(
        slots_, [&](const Slot& s) { return s.role == ConsoleRole::observer && s.address == address; });
    if (static_cast<std::size_t>(from_address) >= limits_.observers_per_address) {
      ++counts_.refused_observers_per_address;
      return Admission::refused(Refused::too_many, "too many observers from " + address + " (" +
                                                       std::to_string(limits_.observers_per_address) + ")");
    }
  }
  slots_.push_back({sink, role, address});
  return Taken{};
}

std::size_t ConsoleSlots::operators() {
  drop_gone();
  return static_cast<std::size_t>(
      std::ranges::count_if(slots_, [](const Slot& s) { return s.role == ConsoleRole::operator_console; }));
}

ConsoleCounts ConsoleSlots::counts() {
  drop_gone();
  ConsoleCounts c = counts_;
  for (const Slot& s : slots_) ++(s.role == ConsoleRole::operator_console ? c.operators : c.observers);
  return c;
}

}  // namespace leadtime::server
