#include "shared/protocol/signing.hpp"

#include <openssl/crypto.h>
#include <openssl/evp.h>
#include <openssl/hmac.h>

#include <array>
#include <cstring>

#include "shared/protocol/wire.hpp"

namespace leadtime::wire {
namespace {

static_assert(signature_size <= max_tag_size);

constexpr std::size_t tag_size_offset = 4;  // see the layout in wire.hpp

using Digest = std::array<unsigned char, EVP_MAX_MD_SIZE>;

// The full 32-byte HMAC-SHA-256 of `data`, or false if OpenSSL refused.
bool mac(const LinkKey& key, std::span<const std::byte> data, Digest& out) noexcept {
  if (key.size() == 0) return false;
  unsigned int out_size = 0;
  const unsigned char* result =
      HMAC(EVP_sha256(), key.bytes().data(), static_cast<int>(key.size()),
           reinterpret_cast<const unsigned char*>(data.data()), data.size(), out.data(), &out_size);
  return result != nullptr && out_size >= signature_size;
}

}  // namespace

bool sign(const LinkKey& key, std::span<std::byte> datagram) noexcept {
  if (datagram.size() < header_size + signature_size) return false;
  if (std::to_integer<std::uint8_t>(datagram[tag_size_offset]) != signature_size) return false;
  const auto body = datagram.first(datagram.size() - signature_size);
  Digest digest{};
  if (!mac(key, body, digest)) return false;
  std::memcpy(datagram.data() + body.size(), digest.data(), signature_size);
  return true;
}

bool verify(const LinkKey& key, std::span<const std::byte> signed_bytes, std::span<const std::byte> tag) noexcept {
  if (tag.size() != signature_size) return false;
  Digest digest{};
  if (!mac(key, signed_bytes, digest)) return false;
  const bool match = CRYPTO_memcmp(digest.data(), tag.data(), signature_size) == 0;
  // The right tag for bytes an attacker chose must not linger on the stack.
  OPENSSL_cleanse(digest.data(), digest.size());
  return match;
}

}  // namespace leadtime::wire
