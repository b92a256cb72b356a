#pragma once

// Authentication tags of the wire protocol: HMAC-SHA-256 under the link key,
// truncated to 128 bits (as RFC 4868 truncates it for IPsec), written into the
// tag room that wire::encode leaves after the payload.

#include <cstddef>
#include <cstdint>
#include <span>

#include "shared/protocol/link_key.hpp"

namespace leadtime::wire {

inline constexpr std::uint8_t signature_size = 16;

// Nothing here allocates, but OpenSSL 3's one-shot HMAC() does (13 small
// allocations, about 2.6 us a call): fine for the network threads, not for the haptic one.

// `datagram` is a whole encoded datagram whose header declares a tag of
// signature_size bytes; signs every byte before the tag and writes the tag
// into its last signature_size bytes. False if the datagram is not like that
// or the key is empty (moved from).
[[nodiscard]] bool sign(const LinkKey& key, std::span<std::byte> datagram) noexcept;

// True if `tag` is the signature_size-byte tag of `signed_bytes` under `key`.
// Compares in constant time, so the time taken says nothing about the tag.
[[nodiscard]] bool verify(const LinkKey& key, std::span<const std::byte> signed_bytes,
                          std::span<const std::byte> tag) noexcept;

}  // namespace leadtime::wire
