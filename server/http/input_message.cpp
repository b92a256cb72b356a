#include "server/http/input_message.hpp"

#include <array>
#include <cmath>
#include <nlohmann/json.hpp>

#include "server/config/json_fields.hpp"
#include "shared/core/error.hpp"

namespace leadtime::server {

namespace {

// "synthetic": leadtime-subject, a simulated operator (the recorded data say so).
constexpr std::array<std::string_view, 8> input_sources = {"keyboard", "pad",    "gamepad", "xr",
                                                           "haptic",   "touch",  "script",  "synthetic"};
constexpr long long max_sequence = 9'007'199'254'740'991LL;  // JavaScript's safe integers
// A target beyond this is no room's: an error, not something to bound.
constexpr double max_target_m = 100.0;

std::string source_of(JsonFields& f) {
  std::string source = f.text("source", 32).value_or("script");
  bool known = false;
  for (const auto s : input_sources) known = known || s == source;
  if (!known) f.fail("source", "must be one of keyboard, pad, gamepad, xr, haptic, touch, script, synthetic");
  return source;
}

OperatorInput drive_input(JsonFields& f) {
  OperatorInput in;
  in.sequence = f.required_integer("seq", 0, max_sequence);
  in.client_time_ms = f.number("client_time_ms", -1e15, 1e15).value_or(0.0);
  // Out-of-limit values are clamped by the session; absurd ones are errors.
  in.command.speed_mps = f.required_number("speed_mps", -100.0, 100.0);
  in.command.curvature_per_m = f.required_number("curvature_per_m", -1000.0, 1000.0);
  in.source = source_of(f);
  return in;
}

Eigen::Vector3d point_of(JsonFields& f, const char* key) {
  const nlohmann::json* v = f.any(key);
  if (v == nullptr) f.fail(key, "is required");
  if (!v->is_array() || v->size() != 3) f.fail(key, "must be an array of 3 numbers [x, y, z] in metres");
  Eigen::Vector3d p;
  for (std::size_t i = 0; i < 3; ++i) {
    const auto& e = (*v)[i];
    if (!e.is_number()) f.fail(key, "must be an array of 3 numbers [x, y, z] in metres");
    const double x = e.get<double>();
    if (!std::isfinite(x) || std::abs(x) > max_target_m) {
      f.fail(key, "must hold finite numbers within ±" + std::to_string(static_cast<int>(max_target_m)) + " m");
    }
    p[static_cast<Eigen::Index>(i)] = x;
  }
  return p;
}

ArmTargetInput arm_target(JsonFields& f) {
  ArmTargetInput in;
  in.sequence = f.required_integer("seq", 0, max_sequence);
  in.client_time_ms = f.number("client_time_ms", -1e15, 1e15).value_or(0.0);
  // Out-of-reach targets are bounded by the session's virtual walls.
  in.base_m = point_of(f, "base_m");
  in.source = source_of(f);
  return in;
}

// A short name or version: letters, digits and . _ + -, nothing a log or a query would trip on.
std::string label_of(JsonFields& f, const char* key, const char* what) {
  const std::string value = f.required_text(key, 32);
  bool plain = !value.empty();
  for (const char c : value) {
    plain = plain && ((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' ||
                      c == '_' || c == '+' || c == '-');
  }
  if (!plain) f.fail(key, std::string("must be ") + what + ": 1 to 32 letters, digits or . _ + -");
  return value;
}

ClientInfo client_info(JsonFields& f) {
  ClientInfo info;
  info.stereo_mode = f.required_text("stereo_mode", 32);
  bool known = false;
  for (const auto m : stereo_modes) known = known || m == info.stereo_mode;
  if (!known) f.fail("stereo_mode", "must be one of mono, anaglyph, side-by-side, cross-eyed, top-bottom, xr");
  info.client = label_of(f, "client", "the client's name, e.g. \"console\"");
  info.version = label_of(f, "version", "the client's version, e.g. \"0.1.0\"");
  return info;
}

}  // namespace

InputMessage parse_input_message(std::string_view text) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    // Not only syntax: a number too large for a double (1e400) is out_of_range.
    return std::string("malformed JSON: ") + e.what();
  }
  try {
    JsonFields f(j, "");
    const std::string type = f.required_text("type", 32);
    InputMessage out;
    if (type == "input") {
      out = drive_input(f);
    } else if (type == "arm_target") {
      out = arm_target(f);
    } else if (type == "client_info") {
      out = client_info(f);
    } else if (type == "ready") {
      out = ReadyMessage{};
    } else {
      f.fail("type", "must be \"input\", \"arm_target\", \"client_info\" or \"ready\" (the messages a console sends)");
    }
    f.finish();
    return out;
  } catch (const Error& e) {
    return std::string(e.what());
  }
}

}  // namespace leadtime::server
