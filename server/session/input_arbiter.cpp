#include "server/session/input_arbiter.hpp"

namespace leadtime::server {

using std::chrono::nanoseconds;

void InputArbiter::heard(nanoseconds now, std::string_view source) {
  source_ = source;
  last_input_at_ = now;
  if (timed_out_) {
    timed_out_ = false;
    records_.record(storage::EventRecord{session_id_, now, std::string(params_.live_event), std::string(source)});
  }
}

InputArbiter::Use InputArbiter::console_input(nanoseconds now, std::string_view source) {
  if (params_.device_first && now < device_until_) return Use::record_only;
  heard(now, source);
  return Use::obey;
}

void InputArbiter::device_input(nanoseconds now) {
  if (params_.device_first) device_until_ = now + params_.device_hold;
  heard(now, device_source);
}

bool InputArbiter::device_released() noexcept {
  device_until_ = nanoseconds::min();
  return source_ == device_source && !timed_out_;
}

void InputArbiter::check_timeout(nanoseconds now) {
  if (timed_out_ || live(now)) return;
  timed_out_ = true;
  records_.record(
      storage::EventRecord{session_id_, now, std::string(params_.timeout_event), std::string(params_.timeout_detail)});
}

}  // namespace leadtime::server
