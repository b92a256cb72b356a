#include "server/http/route_table.hpp"

#include <algorithm>
#include <charconv>
#include <string>

#include "shared/core/error.hpp"

namespace leadtime::server {

namespace http = boost::beast::http;
using nlohmann::json;

namespace {

constexpr std::string_view id_segment = "{id}";

// "/api/studies/12" → {"api", "studies", "12"}.
std::vector<std::string_view> split(std::string_view path) {
  std::vector<std::string_view> segments;
  if (path.empty() || path.front() != '/') return segments;
  std::size_t begin = 1;
  while (true) {
    const std::size_t slash = path.find('/', begin);
    segments.push_back(path.substr(begin, slash == std::string_view::npos ? std::string_view::npos : slash - begin));
    if (slash == std::string_view::npos) return segments;
    begin = slash + 1;
  }
}

// The order of Allow: "GET, POST", "GET, PATCH, DELETE".
int allow_rank(http::verb v) {
  switch (v) {
    case http::verb::get:
      return 0;
    case http::verb::post:
      return 1;
    case http::verb::put:
      return 2;
    case http::verb::patch:
      return 3;
    case http::verb::delete_:
      return 4;
    default:
      return 5;
  }
}

bool is_upgrade(const Route& r) {
  return std::holds_alternative<UpgradeHandler>(r.handler);
}

void replace_all(std::string& text, std::string_view what, std::string_view with) {
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + with.size())) {
    text.replace(at, what.size(), with);
  }
}

}  // namespace

std::optional<std::int64_t> parse_id(std::string_view text) noexcept {
  std::int64_t id = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), id);
  if (ec != std::errc{} || end != text.data() + text.size() || id <= 0 || text.front() == '+') return std::nullopt;
  return id;
}

std::string route_name(const Route& route) {
  return std::string(http::to_string(route.method)) + " " + std::string(route.pattern);
}

RouteTable::RouteTable(std::vector<Route> routes) : routes_(std::move(routes)) {
  for (const Route& r : routes_) {
    const std::string name = "route table: " + route_name(r);
    if (r.who == Who::unset) {
      throw Error(name + " has no rule for who may call it: give it one (a Who, server/http/access.hpp)");
    }
    if (std::holds_alternative<std::monostate>(r.handler)) throw Error(name + " has no handler");
    if (r.method == http::verb::unknown) throw Error(name + " has no method");
    if (is_upgrade(r) && r.method != http::verb::get) throw Error(name + ": a WebSocket upgrade is a GET");
    Pattern p;
    if (r.pattern.size() < 2 || r.pattern.front() != '/') throw Error(name + ": a pattern starts with '/'");
    p.segments = split(r.pattern);
    p.id_at = p.segments.size();
    for (std::size_t i = 0; i < p.segments.size(); ++i) {
      const std::string_view s = p.segments[i];
      if (s == id_segment) {
        if (p.id_at != p.segments.size()) throw Error(name + ": a pattern has at most one {id}");
        p.id_at = i;
      } else if (s.empty() || s.find_first_of("{}?") != std::string_view::npos) {
        throw Error(name + ": segment '" + std::string(s) + "' is neither a name nor {id}");
      }
    }
    if (!r.bad_id.empty() && p.id_at == p.segments.size()) throw Error(name + ": bad_id without an {id}");
    patterns_.push_back(std::move(p));
  }
  for (std::size_t i = 0; i < routes_.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      const Route& a = routes_[i];
      const Route& b = routes_[j];
      if (a.pattern == b.pattern) {
        if (a.method == b.method) throw Error("route table: " + route_name(a) + " is there twice");
        if (a.bad_id != b.bad_id || is_upgrade(a) != is_upgrade(b)) {
          throw Error("route table: " + route_name(a) + " and " + route_name(b) +
                      " share a pattern, so their bad_id and kind (API or WebSocket) must agree");
        }
        continue;
      }
      const Pattern& pa = patterns_[i];
      const Pattern& pb = patterns_[j];
      bool overlap = pa.segments.size() == pb.segments.size();
      for (std::size_t s = 0; overlap && s < pa.segments.size(); ++s) {
        overlap = pa.segments[s] == pb.segments[s] || s == pa.id_at || s == pb.id_at;
      }
      if (overlap) {
        throw Error("route table: " + std::string(a.pattern) + " and " + std::string(b.pattern) +
                    " both match one path");
      }
    }
  }
}

std::variant<RouteTable::Match, ApiResponse> RouteTable::find(http::verb method, std::string_view path,
                                                              bool upgrade) const {
  const auto no_route = [&] {
    return api_error(http::status::not_found,
                     upgrade ? "no WebSocket route " + std::string(path)
                             : "no route for " + std::string(http::to_string(method)) + " " + std::string(path));
  };
  const std::vector<std::string_view> segments = split(path);
  std::optional<std::size_t> hit;
  for (std::size_t i = 0; i < routes_.size() && !hit; ++i) {
    const Pattern& p = patterns_[i];
    if (is_upgrade(routes_[i]) != upgrade || p.segments.size() != segments.size()) continue;
    bool same = true;
    for (std::size_t s = 0; same && s < segments.size(); ++s) {
      same = s == p.id_at ? !segments[s].empty() : segments[s] == p.segments[s];
    }
    if (same) hit = i;
  }
  if (!hit) return no_route();
  const Route& first = routes_[*hit];
  Match m;
  if (patterns_[*hit].id_at < segments.size()) {
    m.id_text = segments[patterns_[*hit].id_at];
    const auto id = parse_id(m.id_text);
    if (!id) {
      if (first.bad_id.empty()) return no_route();
      std::string message(first.bad_id);
      replace_all(message, "{id}", m.id_text);
      replace_all(message, "{path}", path);
      return api_error(http::status::not_found, std::move(message));
    }
    m.id = *id;
  }
  std::vector<http::verb> allowed;
  for (const Route& r : routes_) {
    if (r.pattern != first.pattern) continue;
    if (r.method == method) {
      m.route = &r;
      return m;
    }
    allowed.push_back(r.method);
  }
  std::sort(allowed.begin(), allowed.end(), [](http::verb a, http::verb b) { return allow_rank(a) < allow_rank(b); });
  std::string allow;
  for (const http::verb v : allowed) allow += (allow.empty() ? "" : ", ") + std::string(http::to_string(v));
  return method_not_allowed(method, path, std::move(allow));
}

json RouteTable::to_json() const {
  json list = json::array();
  for (const Route& r : routes_) {
    list.push_back({{"method", std::string(http::to_string(r.method))},
                    {"path", r.pattern},
                    {"who", to_string(r.who)},
                    {"rule", describe(r.who)},
                    {"websocket", is_upgrade(r)}});
  }
  return list;
}

}  // namespace leadtime::server
