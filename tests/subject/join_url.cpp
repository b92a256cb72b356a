#include "tests/subject/join_url.hpp"

#include <charconv>

#include "shared/core/error.hpp"
#include "shared/core/random_token.hpp"

namespace leadtime::subject {

namespace {

[[noreturn]] void refuse(std::string_view url, const std::string& why) {
  throw Error("--join-url " + std::string(url) + ": " + why);
}

}  // namespace

JoinLink parse_join_url(std::string_view url) {
  constexpr std::string_view scheme = "http://";
  if (!url.starts_with(scheme)) refuse(url, "must start with http:// (the link the experimenter pages show)");
  const std::string_view rest = url.substr(scheme.size());
  const std::size_t path_at = rest.find_first_of("/?");
  std::string authority(rest.substr(0, path_at));
  const std::string_view tail = path_at == std::string_view::npos ? std::string_view() : rest.substr(path_at);
  if (authority.empty()) refuse(url, "has no host");
  // HOST[:PORT], the host bracketed when IPv6.
  const std::size_t colon = authority.rfind(':');
  const bool has_port = colon != std::string::npos && authority.find(']', colon) == std::string::npos &&
                        (authority.front() != '[' || authority[colon - 1] == ']');
  std::string host = has_port ? authority.substr(0, colon) : authority;
  const std::string port = has_port ? authority.substr(colon + 1) : std::string("80");
  if (host == "localhost") host = "127.0.0.1";
  JoinLink link;
  link.server = parse_endpoint(host + ":" + port, "--join-url's host and port");

  const std::size_t query_at = tail.find('?');
  if (query_at == std::string_view::npos) refuse(url, "has no ?session=N&token=JOIN");
  if (tail.substr(0, query_at) != "/" && !tail.substr(0, query_at).empty()) {
    refuse(url, "names the path " + std::string(tail.substr(0, query_at)) + ", not the console's /");
  }
  std::string_view query = tail.substr(query_at + 1);
  if (const std::size_t hash = query.find('#'); hash != std::string_view::npos) query = query.substr(0, hash);
  bool have_session = false;
  while (!query.empty()) {
    const std::size_t amp = query.find('&');
    const std::string_view pair = query.substr(0, amp);
    query = amp == std::string_view::npos ? std::string_view() : query.substr(amp + 1);
    const std::size_t eq = pair.find('=');
    const std::string_view key = pair.substr(0, eq);
    const std::string_view value = eq == std::string_view::npos ? std::string_view() : pair.substr(eq + 1);
    if (key == "session") {
      const auto [end, ec] = std::from_chars(value.data(), value.data() + value.size(), link.session_id);
      if (ec != std::errc() || end != value.data() + value.size() || link.session_id == 0) {
        refuse(url, "session must be a positive whole number, not '" + std::string(value) + "'");
      }
      have_session = true;
    } else if (key == "token") {
      if (const std::string problem = join_token_problem(value); !problem.empty()) refuse(url, "token: " + problem);
      link.join_token = std::string(value);
    } else if (key == "watch") {
      refuse(url, "is a watch link: it observes and cannot operate; give the operator console link (…&token=…)");
    }
  }
  if (!have_session) refuse(url, "has no session=N");
  if (link.join_token.empty()) refuse(url, "has no token=JOIN: without it the console only observes");
  return link;
}

}  // namespace leadtime::subject
