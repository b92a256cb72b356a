#pragma once

// The link key the tests sign with: 32 fixed bytes.

#include <array>
#include <cstddef>

#include "shared/protocol/link_key.hpp"

namespace leadtime::testing {

inline wire::LinkKey test_key() {
  std::array<std::byte, 32> k{};
  for (std::size_t i = 0; i < k.size(); ++i) k[i] = static_cast<std::byte>(i * 7 + 1);
  return wire::LinkKey(k);
}

}  // namespace leadtime::testing
