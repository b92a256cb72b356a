#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace leadtime {

// A numeric IPv4/IPv6 host and a UDP/TCP port, as given on the command line
// ("127.0.0.1:7100", "[::1]:7100").
struct Endpoint {
  std::string host;
  std::uint16_t port = 0;

  [[nodiscard]] std::string to_string() const;
};

// Parses HOST:PORT, spelling the host canonically so equal addresses compare
// equal as text; throws leadtime::Error naming `what` (the flag or field)
// and the bad value. The host must be a numeric address; port 1..65535, or 0
// when `allow_port_zero` (bind to any free port).
[[nodiscard]] Endpoint parse_endpoint(std::string_view text, std::string_view what,
                                      bool allow_port_zero = false);

}  // namespace leadtime
