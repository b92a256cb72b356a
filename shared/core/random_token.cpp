#include "shared/core/random_token.hpp"

#include <openssl/rand.h>

#include <array>

#include "shared/core/error.hpp"

namespace leadtime {

std::string make_token() {
  std::array<unsigned char, 32> bytes{};
  if (RAND_bytes(bytes.data(), static_cast<int>(bytes.size())) != 1) throw Error("no random bytes for a token");
  static constexpr char hex[] = "0123456789abcdef";
  std::string token;
  token.reserve(bytes.size() * 2);
  for (const unsigned char b : bytes) {
    token.push_back(hex[b >> 4]);
    token.push_back(hex[b & 0xF]);
  }
  return token;
}

}  // namespace leadtime
