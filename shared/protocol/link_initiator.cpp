#include "shared/protocol/link_initiator.hpp"

namespace leadtime::wire {

LinkInitiator::LinkInitiator(const LinkKey& key, std::uint32_t session_id) noexcept
    : link_key_(key), session_id_(session_id), receiver_(KeyView(key_), session_id, 0) {}

bool LinkInitiator::begin() noexcept {
  handshaking_ = random_bytes(nonce_);
  return handshaking_;
}

ReceiveVerdict LinkInitiator::open(std::span<const std::byte> bytes, Datagram& out) noexcept {
  event_ = Bound{};
  const ReceiveVerdict v = judge(bytes, out);
  counters_.count(v);
  return v;
}

ReceiveVerdict LinkInitiator::judge(std::span<const std::byte> bytes, Datagram& out) noexcept {
  std::span<const std::byte> tag;
  const ReceiveVerdict framing = open_framing(bytes, out, tag);
  if (framing != ReceiveVerdict::ok) return framing;
  const auto signed_part = bytes.first(bytes.size() - tag.size());
  if (const auto* w = std::get_if<Welcome>(&out.payload)) return take_welcome(signed_part, tag, out.header, *w);
  if (!bound_) return ReceiveVerdict::no_handshake;
  return receiver_.check_framed(signed_part, tag, out.header);
}

ReceiveVerdict LinkInitiator::take_welcome(std::span<const std::byte> signed_part, std::span<const std::byte> tag,
                                           const Header& h, const Welcome& w) noexcept {
  if (h.session_id != session_id_) return ReceiveVerdict::wrong_session;
  // The welcome of the handshake made, repeated for a repeated hello: nothing new.
  if (bound_ && !handshaking_ && h.binding == binding_ && w.agent_run == agent_run_) {
    return verify(KeyView(key_), signed_part, tag) ? ReceiveVerdict::ok : ReceiveVerdict::forged;
  }
  if (!handshaking_ || w.server_nonce != nonce_) return ReceiveVerdict::wrong_nonce;
  SessionKey key{};
  if (!derive_session_key(link_key_, session_id_, h.binding, nonce_, w.agent_nonce, key)) return ReceiveVerdict::forged;
  if (!verify(KeyView(key), signed_part, tag)) return ReceiveVerdict::forged;
  key_ = key;
  binding_ = h.binding;
  bound_ = true;
  handshaking_ = false;
  receiver_.rebind(KeyView(key_), session_id_, binding_);
  ++handshakes_;
  event_.now = true;
  event_.agent_restarted = any_run_ && w.agent_run != agent_run_;
  event_.fresh_session = (w.flags & welcome_fresh_session) != 0;
  any_run_ = true;
  agent_run_ = w.agent_run;
  return ReceiveVerdict::ok;
}

}  // namespace leadtime::wire
