#pragma once

// Golden datagrams and frames written out byte by byte in the tests.

#include <cstddef>
#include <initializer_list>
#include <vector>

namespace leadtime::testing {

inline std::vector<std::byte> bytes(std::initializer_list<unsigned> values) {
  std::vector<std::byte> out;
  for (const unsigned v : values) out.push_back(static_cast<std::byte>(v));
  return out;
}

}  // namespace leadtime::testing
