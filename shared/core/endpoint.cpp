#include "shared/core/endpoint.hpp"

#include <arpa/inet.h>

#include <charconv>
#include <optional>

#include "shared/core/error.hpp"

namespace leadtime {
namespace {

// The address in its one canonical spelling ("0:0::1" → "::1"), or nothing if
// `host` is not a numeric IPv4 or IPv6 address.
std::optional<std::string> canonical_address(const std::string& host) {
  unsigned char buf[sizeof(in6_addr)];
  char text[INET6_ADDRSTRLEN];
  for (const int family : {AF_INET, AF_INET6}) {
    if (inet_pton(family, host.c_str(), buf) == 1 && inet_ntop(family, buf, text, sizeof text) != nullptr) {
      return std::string(text);
    }
  }
  return std::nullopt;
}

}  // namespace

std::string Endpoint::to_string() const {
  const bool v6 = host.find(':') != std::string::npos;
  return (v6 ? "[" + host + "]" : host) + ":" + std::to_string(port);
}

Endpoint parse_endpoint(std::string_view text, std::string_view what, bool allow_port_zero) {
  const std::string shown = std::string(what) + " '" + std::string(text) + "'";
  const auto colon = text.rfind(':');
  if (colon == std::string_view::npos || colon == 0 || colon + 1 == text.size()) {
    throw Error(shown + ": expected HOST:PORT, e.g. 127.0.0.1:7100");
  }
  std::string host(text.substr(0, colon));
  if (host.size() > 2 && host.front() == '[' && host.back() == ']') {
    host = host.substr(1, host.size() - 2);
  }
  const auto canonical = canonical_address(host);
  if (!canonical) throw Error(shown + ": host '" + host + "' is not a numeric IPv4 or IPv6 address");
  host = *canonical;
  const std::string_view port_text = text.substr(colon + 1);
  unsigned long port = 0;
  const auto [end, ec] = std::from_chars(port_text.data(), port_text.data() + port_text.size(), port);
  if (ec != std::errc{} || end != port_text.data() + port_text.size() || port > 65535 ||
      (port == 0 && !allow_port_zero)) {
    throw Error(shown + ": port '" + std::string(port_text) + "' must be a number from " +
                (allow_port_zero ? "0" : "1") + " to 65535");
  }
  return Endpoint{std::move(host), static_cast<std::uint16_t>(port)};
}

}  // namespace leadtime
