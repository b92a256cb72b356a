#include "server/http/query.hpp"

#include <algorithm>

#include "server/http/route_replies.hpp"

namespace leadtime::server {

namespace {

int hex_digit(char c) noexcept {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

// %XX and '+' decoded into `out`; false at a malformed escape.
bool decode(std::string_view text, std::string& out) {
  out.clear();
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '+') {
      out.push_back(' ');
    } else if (text[i] == '%') {
      const int hi = i + 2 < text.size() ? hex_digit(text[i + 1]) : -1;
      const int lo = hi >= 0 ? hex_digit(text[i + 2]) : -1;
      if (lo < 0) return false;
      out.push_back(static_cast<char>(hi * 16 + lo));
      i += 2;
    } else {
      out.push_back(text[i]);
    }
  }
  return true;
}

}  // namespace

Query::Query(std::string_view text) {
  std::size_t begin = 0;
  while (begin < text.size()) {
    const std::size_t end = std::min(text.find('&', begin), text.size());
    const std::string_view pair = text.substr(begin, end - begin);
    begin = end + 1;
    if (pair.empty()) continue;
    const std::size_t eq = pair.find('=');
    const std::string_view raw_name = pair.substr(0, eq);
    Parameter p;
    if (!decode(raw_name, p.name)) {
      p.name = raw_name;  // named as sent
      p.malformed = true;
    }
    if (!decode(eq == std::string_view::npos ? std::string_view() : pair.substr(eq + 1), p.value)) p.malformed = true;
    parameters_.push_back(std::move(p));
  }
}

Query Query::of_target(std::string_view target) {
  const auto q = target.find('?');
  return q == std::string_view::npos ? Query() : Query(target.substr(q + 1));
}

const std::string& Query::value_of(const Parameter& p) {
  if (p.malformed) {
    throw bad_request("query parameter '" + p.name + "' has a malformed %-escape");
  }
  return p.value;
}

std::optional<std::string> Query::value(std::string_view name) const {
  for (const Parameter& p : parameters_) {
    if (p.name == name) return value_of(p);
  }
  return std::nullopt;
}

}  // namespace leadtime::server
