#include "shared/protocol/signing.hpp"

#include <openssl/crypto.h>
#include <openssl/evp.h>
#include <openssl/hmac.h>
#include <openssl/rand.h>

#include <cstring>
#include <string_view>

#include "shared/protocol/byte_io.hpp"
#include "shared/protocol/wire.hpp"

namespace leadtime::wire {
namespace {

static_assert(signature_size <= max_tag_size);

constexpr std::size_t tag_size_offset = 4;  // see the layout in wire.hpp

using Digest = std::array<unsigned char, EVP_MAX_MD_SIZE>;

// The full 32-byte HMAC-SHA-256 of `data`, or false if OpenSSL refused.
bool mac(KeyView key, std::span<const std::byte> data, Digest& out) noexcept {
  if (key.empty()) return false;
  unsigned int out_size = 0;
  const unsigned char* result =
      HMAC(EVP_sha256(), key.data(), static_cast<int>(key.size()), reinterpret_cast<const unsigned char*>(data.data()),
           data.size(), out.data(), &out_size);
  return result != nullptr && out_size >= session_key_size;
}

}  // namespace

bool sign(KeyView key, std::span<std::byte> datagram) noexcept {
  if (datagram.size() < header_size + signature_size) return false;
  if (std::to_integer<std::uint8_t>(datagram[tag_size_offset]) != signature_size) return false;
  const auto body = datagram.first(datagram.size() - signature_size);
  Digest digest{};
  if (!mac(key, body, digest)) return false;
  std::memcpy(datagram.data() + body.size(), digest.data(), signature_size);
  return true;
}

bool verify(KeyView key, std::span<const std::byte> signed_bytes, std::span<const std::byte> tag) noexcept {
  if (tag.size() != signature_size) return false;
  Digest digest{};
  if (!mac(key, signed_bytes, digest)) return false;
  const bool match = CRYPTO_memcmp(digest.data(), tag.data(), signature_size) == 0;
  // The right tag for bytes an attacker chose must not linger on the stack.
  OPENSSL_cleanse(digest.data(), digest.size());
  return match;
}

bool derive_session_key(const LinkKey& link, std::uint32_t session_id, std::uint32_t binding,
                        std::span<const std::byte> server_nonce, std::span<const std::byte> agent_nonce,
                        SessionKey& out) noexcept {
  constexpr std::string_view label = "leadtime session key";
  std::array<std::byte, label.size() + 8 + 2 * nonce_size> input{};
  ByteWriter w(input);
  for (const char c : label) w.u8(static_cast<std::uint8_t>(c));
  w.u32(session_id);
  w.u32(binding);
  w.bytes(server_nonce.first(std::min(server_nonce.size(), nonce_size)));
  w.bytes(agent_nonce.first(std::min(agent_nonce.size(), nonce_size)));
  if (!w.ok() || server_nonce.size() != nonce_size || agent_nonce.size() != nonce_size) return false;
  Digest digest{};
  if (!mac(link.bytes(), input, digest)) return false;
  std::memcpy(out.data(), digest.data(), out.size());
  OPENSSL_cleanse(digest.data(), digest.size());
  return true;
}

bool random_bytes(std::span<std::byte> out) noexcept {
  return RAND_bytes(reinterpret_cast<unsigned char*>(out.data()), static_cast<int>(out.size())) == 1;
}

}  // namespace leadtime::wire
