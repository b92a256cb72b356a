#include "server/http/input_message.hpp"

#include <array>
#include <nlohmann/json.hpp>

#include "server/config/json_fields.hpp"
#include "shared/core/error.hpp"

namespace leadtime::server {

namespace {

constexpr std::array<std::string_view, 7> input_sources = {"keyboard", "pad",   "gamepad", "xr",
                                                           "haptic",   "touch", "script"};

}  // namespace

std::variant<OperatorInput, std::string> parse_input_message(std::string_view text) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    return std::string("malformed JSON: ") + e.what();
  }
  try {
    JsonFields f(j, "");
    const std::string type = f.required_text("type", 32);
    if (type != "input") f.fail("type", "must be \"input\" (the only message a console sends)");
    OperatorInput in;
    in.sequence = f.required_integer("seq", 0, 9'007'199'254'740'991LL);  // JavaScript's safe integers
    in.client_time_ms = f.number("client_time_ms", -1e15, 1e15).value_or(0.0);
    // Out-of-limit values are clamped by the session; absurd ones are errors.
    in.command.speed_mps = f.required_number("speed_mps", -100.0, 100.0);
    in.command.curvature_per_m = f.required_number("curvature_per_m", -1000.0, 1000.0);
    in.source = f.text("source", 32).value_or("script");
    bool known = false;
    for (const auto s : input_sources) known = known || s == in.source;
    if (!known) f.fail("source", "must be one of keyboard, pad, gamepad, xr, haptic, touch, script");
    f.finish();
    return in;
  } catch (const Error& e) {
    return std::string(e.what());
  }
}

}  // namespace leadtime::server
