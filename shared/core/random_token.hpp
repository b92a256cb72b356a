#pragma once

// Secrets for access (docs/access.md): the experimenter token and each
// session's join token. From OpenSSL's random generator.

#include <algorithm>
#include <string>
#include <string_view>

namespace leadtime {

// 32 random bytes as 64 lowercase hex digits. Throws leadtime::Error when
// the generator has no random bytes to give.
[[nodiscard]] std::string make_token();

// What a token may hold: letters, digits, '_' and '-' (make_token's hex
// digits, and a token an experimenter chose).
[[nodiscard]] constexpr bool is_token_char(char c) noexcept {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
}

// For a program's --join-token flag: "" when `text` can be a join token,
// otherwise what is wrong with it.
[[nodiscard]] inline std::string join_token_problem(std::string_view text) {
  const bool ok = !text.empty() && std::all_of(text.begin(), text.end(), is_token_char);
  return ok ? std::string() : std::string("a join token has only letters, digits, '_' and '-'");
}

}  // namespace leadtime
