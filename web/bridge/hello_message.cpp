#include "web/bridge/hello_message.hpp"

#include <nlohmann/json.hpp>

#include "shared/core/error.hpp"

namespace leadtime::bridge {

using nlohmann::json;

std::string make_hello(const DeviceInfo& info, double force_limit_n, double rate_hz) {
  const Workspace& w = info.workspace;
  const json hello{
      {"type", "hello"},
      {"device", info.backend},
      {"name", info.model},
      {"force_limit_n", force_limit_n},
      {"rate_hz", rate_hz},
      {"workspace_m",
       {{"x", {w.min_m.x(), w.max_m.x()}}, {"y", {w.min_m.y(), w.max_m.y()}}, {"z", {w.min_m.z(), w.max_m.z()}}}},
  };
  // A device name from a driver need not be UTF-8.
  return hello.dump(-1, ' ', false, json::error_handler_t::replace);
}

ServerText parse_server_text(std::string_view text) {
  const json j = json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) throw Error("the server sent text that is not a JSON object");
  const auto type = j.find("type");
  if (type == j.end() || !type->is_string()) throw Error("the server sent a JSON message without a \"type\"");
  if (*type == "welcome") {
    const auto id = j.find("session_id");
    if (id == j.end() || !id->is_number_unsigned()) throw Error("the server's welcome has no numeric \"session_id\"");
    Welcome w;
    w.session_id = id->get<std::uint64_t>();
    if (const auto mode = j.find("mode"); mode != j.end() && mode->is_string()) w.mode = mode->get<std::string>();
    return w;
  }
  if (*type == "error") {
    const auto reason = j.find("error");
    return ServerError{reason != j.end() && reason->is_string() ? reason->get<std::string>()
                                                                : std::string("(no reason given)")};
  }
  throw Error("the server sent a message of unknown type '" + type->get<std::string>() + "'");
}

}  // namespace leadtime::bridge
