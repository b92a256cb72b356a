#pragma once

// Authentication tags of the wire protocol: HMAC-SHA-256 truncated to 128
// bits (as RFC 4868 truncates it for IPsec), written into the tag room that
// wire::encode leaves after the payload. A hello is signed with the link key
// itself; every other datagram with the session key that the handshake
// derives from the link key and both sides' nonces (docs/wire-protocol.md).

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "shared/protocol/link_key.hpp"

namespace leadtime::wire {

inline constexpr std::uint8_t signature_size = 16;

// A key's bytes, as the tags use them: a link key's, or a session key's.
using KeyView = std::span<const std::byte>;
inline constexpr std::size_t session_key_size = 32;
using SessionKey = std::array<std::byte, session_key_size>;

// Nothing here allocates, but OpenSSL 3's one-shot HMAC() does (13 small
// allocations, about 2.6 us a call): fine for the network threads, not for the haptic one.

// `datagram` is a whole encoded datagram whose header declares a tag of
// signature_size bytes; signs every byte before the tag and writes the tag
// into its last signature_size bytes. False if the datagram is not like that
// or the key is empty (moved from).
[[nodiscard]] bool sign(KeyView key, std::span<std::byte> datagram) noexcept;
[[nodiscard]] inline bool sign(const LinkKey& key, std::span<std::byte> datagram) noexcept {
  return sign(key.bytes(), datagram);
}

// True if `tag` is the signature_size-byte tag of `signed_bytes` under `key`.
// Compares in constant time, so the time taken says nothing about the tag.
[[nodiscard]] bool verify(KeyView key, std::span<const std::byte> signed_bytes,
                          std::span<const std::byte> tag) noexcept;
[[nodiscard]] inline bool verify(const LinkKey& key, std::span<const std::byte> signed_bytes,
                                 std::span<const std::byte> tag) noexcept {
  return verify(key.bytes(), signed_bytes, tag);
}

// The session key of one handshake: HMAC-SHA-256 under the link key of
// "leadtime session key", the session id, the binding and both nonces.
// False if the link key is empty.
[[nodiscard]] bool derive_session_key(const LinkKey& link, std::uint32_t session_id, std::uint32_t binding,
                                      std::span<const std::byte> server_nonce, std::span<const std::byte> agent_nonce,
                                      SessionKey& out) noexcept;

// Fills `out` from OpenSSL's random generator; false when it has none to give.
[[nodiscard]] bool random_bytes(std::span<std::byte> out) noexcept;

}  // namespace leadtime::wire
