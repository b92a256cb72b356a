#include "shared/protocol/secure_link.hpp"

namespace leadtime::wire {
namespace {

// ReceiveVerdict starts with DecodeError's values, so one converts to the other.
constexpr bool same_value(ReceiveVerdict v, DecodeError e) noexcept {
  return static_cast<std::uint8_t>(v) == static_cast<std::uint8_t>(e);
}
static_assert(decode_error_count == 11);
static_assert(same_value(ReceiveVerdict::ok, DecodeError::ok));
static_assert(same_value(ReceiveVerdict::truncated, DecodeError::truncated));
static_assert(same_value(ReceiveVerdict::oversized, DecodeError::oversized));
static_assert(same_value(ReceiveVerdict::bad_magic, DecodeError::bad_magic));
static_assert(same_value(ReceiveVerdict::bad_version, DecodeError::bad_version));
static_assert(same_value(ReceiveVerdict::unknown_type, DecodeError::unknown_type));
static_assert(same_value(ReceiveVerdict::bad_payload_size, DecodeError::bad_payload_size));
static_assert(same_value(ReceiveVerdict::trailing_bytes, DecodeError::trailing_bytes));
static_assert(same_value(ReceiveVerdict::bad_reserved, DecodeError::bad_reserved));
static_assert(same_value(ReceiveVerdict::bad_tag_size, DecodeError::bad_tag_size));
static_assert(same_value(ReceiveVerdict::non_finite_value, DecodeError::non_finite_value));
static_assert(static_cast<std::size_t>(ReceiveVerdict::expired) + 1 == receive_verdict_count);

}  // namespace

std::string_view to_string(ReceiveVerdict v) noexcept {
  if (static_cast<std::size_t>(v) < decode_error_count) return to_string(static_cast<DecodeError>(v));
  switch (v) {
    case ReceiveVerdict::unsigned_datagram: return "unsigned";
    case ReceiveVerdict::forged: return "forged";
    case ReceiveVerdict::wrong_session: return "wrong_session";
    case ReceiveVerdict::replayed: return "replayed";
    case ReceiveVerdict::too_old: return "too_old";
    case ReceiveVerdict::no_handshake: return "no_handshake";
    case ReceiveVerdict::unbound: return "unbound";
    case ReceiveVerdict::wrong_nonce: return "wrong_nonce";
    case ReceiveVerdict::wrong_peer: return "wrong_peer";
    case ReceiveVerdict::expired: return "expired";
    default: return "unknown";
  }
}

ReceiveVerdict to_verdict(DecodeError e) noexcept { return static_cast<ReceiveVerdict>(e); }

ReceiveVerdict open_framing(std::span<const std::byte> bytes, Datagram& out, std::span<const std::byte>& tag) noexcept {
  const DecodeError decoded = decode(bytes, out, &tag);
  if (decoded != DecodeError::ok) return to_verdict(decoded);
  if (tag.empty()) return ReceiveVerdict::unsigned_datagram;
  if (tag.size() != signature_size) return ReceiveVerdict::bad_tag_size;
  return ReceiveVerdict::ok;
}

SecureReceiver::SecureReceiver(KeyView key, std::uint32_t session_id, std::uint32_t binding) noexcept
    : key_(key), session_id_(session_id), binding_(binding) {}

ReceiveVerdict SecureReceiver::open(std::span<const std::byte> bytes, Datagram& out) noexcept {
  const ReceiveVerdict v = check(bytes, out);
  counters_.count(v);
  return v;
}

ReceiveVerdict SecureReceiver::check(std::span<const std::byte> bytes, Datagram& out) noexcept {
  std::span<const std::byte> tag;
  const ReceiveVerdict framing = open_framing(bytes, out, tag);
  if (framing != ReceiveVerdict::ok) return framing;
  return check_framed(bytes.first(bytes.size() - tag.size()), tag, out.header);
}

ReceiveVerdict SecureReceiver::check_framed(std::span<const std::byte> signed_part, std::span<const std::byte> tag,
                                            const Header& h) noexcept {
  if (h.binding != binding_) return ReceiveVerdict::unbound;
  if (!verify(key_, signed_part, tag)) return ReceiveVerdict::forged;
  if (h.session_id != session_id_) return ReceiveVerdict::wrong_session;
  switch (window_.check_and_accept(h.sequence)) {
    case ReplayVerdict::fresh: break;
    case ReplayVerdict::replayed: return ReceiveVerdict::replayed;
    case ReplayVerdict::too_old: return ReceiveVerdict::too_old;
  }
  return ReceiveVerdict::ok;
}

void SecureReceiver::rebind(KeyView key, std::uint32_t session_id, std::uint32_t binding) noexcept {
  key_ = key;
  session_id_ = session_id;
  binding_ = binding;
  window_.reset();
}

std::size_t SecureSender::seal(Datagram& d, std::span<std::byte> out) noexcept {
  d.header.tag_size = signature_size;
  const std::size_t size = encode(d, out);
  if (size == 0) return 0;
  return sign(key_, out.first(size)) ? size : 0;
}

}  // namespace leadtime::wire
