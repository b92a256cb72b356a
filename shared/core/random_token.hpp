#pragma once

// Secrets for access (docs/access.md): the experimenter token and each
// session's join token. From OpenSSL's random generator.

#include <string>

namespace leadtime {

// 32 random bytes as 64 lowercase hex digits. Throws leadtime::Error when
// the generator has no random bytes to give.
[[nodiscard]] std::string make_token();

}  // namespace leadtime
