#pragma once

// Which of the operator's inputs a room obeys, and whether the operator is
// there at all. An engaged haptic device, where the room gives it priority
// (driving), is the only input obeyed while it is engaged and for a short
// hold after each of its cycles; a console's input then is recorded, not
// obeyed. Without any input for the input timeout the operator has gone: the
// room falls back (driving: a stop; catching: automatic catching). Each
// change is a session event (`live_event` with the source, `timeout_event`).

#include <chrono>
#include <cstdint>
#include <string>
#include <string_view>

#include "server/storage/recorder.hpp"

namespace leadtime::server {

struct InputArbiterParams {
  std::chrono::nanoseconds input_timeout{std::chrono::seconds(1)};
  bool device_first = true;                                             // an engaged device silences the consoles
  std::chrono::nanoseconds device_hold{std::chrono::milliseconds(20)};  // after each device cycle
  std::string_view live_event = "input_live";
  std::string_view timeout_event = "input_timeout";
  std::string_view timeout_detail = "no operator input: commanding a stop";
};

class InputArbiter {
 public:
  static constexpr std::string_view device_source = "haptic";

  InputArbiter(std::uint32_t session_id, const InputArbiterParams& params, storage::RecordSink& records) noexcept
      : session_id_(session_id), params_(params), records_(records) {}

  enum class Use : std::uint8_t { obey, record_only };
  // A console's input from `source`.
  [[nodiscard]] Use console_input(std::chrono::nanoseconds now, std::string_view source);
  // One cycle of the engaged device.
  void device_input(std::chrono::nanoseconds now);
  // The device is no longer engaged; true when it was the input being obeyed.
  [[nodiscard]] bool device_released() noexcept;
  // Records the timeout once the operator has been silent for the input timeout.
  void check_timeout(std::chrono::nanoseconds now);

  [[nodiscard]] bool live(std::chrono::nanoseconds now) const noexcept {
    return now - last_input_at_ <= params_.input_timeout;
  }
  [[nodiscard]] bool timed_out() const noexcept { return timed_out_; }
  [[nodiscard]] std::chrono::nanoseconds last_input_at() const noexcept { return last_input_at_; }
  [[nodiscard]] const std::string& source() const noexcept { return source_; }

 private:
  void heard(std::chrono::nanoseconds now, std::string_view source);

  std::uint32_t session_id_;
  InputArbiterParams params_;
  storage::RecordSink& records_;
  std::chrono::nanoseconds last_input_at_{std::chrono::nanoseconds::min() / 2};
  std::chrono::nanoseconds device_until_{std::chrono::nanoseconds::min()};
  bool timed_out_ = true;
  std::string source_;
};

}  // namespace leadtime::server
