#pragma once

// The operator console link the experimenter pages show for a study
// session (docs/experimenter.md): http://HOST:PORT/?session=N&token=JOIN.
// leadtime-subject takes it whole (--join-url) so the link handed to a
// person can be handed to the simulated operator unchanged.

#include <cstdint>
#include <string>
#include <string_view>

#include "shared/core/endpoint.hpp"

namespace leadtime::subject {

struct JoinLink {
  Endpoint server;
  std::uint64_t session_id = 0;
  std::string join_token;
};

// Parses the link; throws leadtime::Error naming what is wrong ("--join-url:
// …"). The host is a numeric address or "localhost" (read as 127.0.0.1);
// without a port, 80. A watch link (?watch=…) is refused: it only observes.
[[nodiscard]] JoinLink parse_join_url(std::string_view url);

}  // namespace leadtime::subject
