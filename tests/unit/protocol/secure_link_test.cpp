#include "shared/protocol/secure_link.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "shared/protocol/signing.hpp"

namespace leadtime::wire {
namespace {

using namespace std::chrono_literals;

LinkKey key_of(char fill) { return LinkKey(std::vector<std::byte>(32, static_cast<std::byte>(fill))); }

Datagram command(std::uint32_t session, std::uint64_t sequence, std::chrono::nanoseconds sent = 1s) {
  Datagram d;
  d.header = {MessageType::drive_command, session, sequence, sent + std::chrono::milliseconds(sequence), 0};
  d.payload = DriveCommand{sent + 100ms, 0.5, 0.25};
  return d;
}

std::vector<std::byte> sealed(const LinkKey& key, Datagram d) {
  std::vector<std::byte> buf(max_datagram_size);
  buf.resize(SecureSender(key).seal(d, buf));
  EXPECT_FALSE(buf.empty());
  return buf;
}

std::vector<std::byte> plain(Datagram d, std::uint8_t tag_size) {
  d.header.tag_size = tag_size;
  std::vector<std::byte> buf(max_datagram_size);
  buf.resize(encode(d, buf));
  return buf;
}

class SecureLink : public ::testing::Test {
 protected:
  ReceiveVerdict open(SecureReceiver& receiver, const std::vector<std::byte>& bytes) {
    return receiver.open(bytes, out_);
  }
  std::vector<std::byte> seal(std::uint32_t session, std::uint64_t sequence, std::chrono::nanoseconds sent = 1s) {
    return sealed(key_, command(session, sequence, sent));
  }

  LinkKey key_ = key_of('k');
  Datagram out_;
};

TEST_F(SecureLink, ASealedDatagramOpensWithItsContents) {
  SecureReceiver receiver(key_, 7);
  Datagram d = command(7, 1);
  std::array<std::byte, max_datagram_size> buf{};
  const std::size_t n = SecureSender(key_).seal(d, buf);
  ASSERT_EQ(n, header_size + DriveCommand::wire_size + signature_size);
  EXPECT_EQ(d.header.tag_size, signature_size);
  ASSERT_EQ(receiver.open(std::span(buf).first(n), out_), ReceiveVerdict::ok);
  EXPECT_EQ(out_.header.session_id, 7u);
  EXPECT_EQ(out_.header.sequence, 1u);
  EXPECT_EQ(std::get<DriveCommand>(out_.payload).speed_mps, 0.5);
  EXPECT_EQ(receiver.counters().accepted(), 1u);
}

TEST_F(SecureLink, SealRefusesABufferTooSmall) {
  Datagram d = command(7, 1);
  std::array<std::byte, header_size + DriveCommand::wire_size + signature_size - 1> small{};
  EXPECT_EQ(SecureSender(key_).seal(d, small), 0u);
}

TEST_F(SecureLink, UnsignedDatagramsAreRefused) {
  SecureReceiver receiver(key_, 7);
  EXPECT_EQ(open(receiver, plain(command(7, 1), 0)), ReceiveVerdict::unsigned_datagram);
  EXPECT_EQ(receiver.counters().get(ReceiveVerdict::unsigned_datagram), 1u);
}

TEST_F(SecureLink, TagsOfAnyOtherSizeAreRefused) {
  SecureReceiver receiver(key_, 7);
  for (const std::uint8_t size : {1, 8, 15, 17, 32}) {
    EXPECT_EQ(open(receiver, plain(command(7, 1), size)), ReceiveVerdict::bad_tag_size) << int{size};
  }
  // Declared longer than any tag: decode refuses it for the same reason.
  auto too_long = plain(command(7, 1), 32);
  too_long[4] = std::byte{33};
  too_long.push_back(std::byte{0});
  EXPECT_EQ(open(receiver, too_long), ReceiveVerdict::bad_tag_size);
  EXPECT_EQ(receiver.counters().get(ReceiveVerdict::bad_tag_size), 6u);
}

TEST_F(SecureLink, TruncatedTagsTrailingBytesAndOversizedDatagramsAreRefusedByName) {
  SecureReceiver receiver(key_, 7);
  const auto good = seal(7, 1);
  for (std::size_t cut = 1; cut <= signature_size; ++cut) {
    EXPECT_EQ(open(receiver, std::vector(good.begin(), good.end() - static_cast<std::ptrdiff_t>(cut))),
              ReceiveVerdict::truncated)
        << "tag cut by " << cut;
  }
  auto longer = good;
  longer.push_back(std::byte{0});
  EXPECT_EQ(open(receiver, longer), ReceiveVerdict::trailing_bytes);
  EXPECT_EQ(open(receiver, std::vector<std::byte>(max_datagram_size + 1)), ReceiveVerdict::oversized);
  // None of them used up the sequence number.
  EXPECT_EQ(open(receiver, good), ReceiveVerdict::ok);
}

TEST_F(SecureLink, EverySingleBitFlipIsRefusedAndEveryFlipPastTheFramingIsForged) {
  const auto good = seal(7, 1);
  std::map<ReceiveVerdict, int> verdicts;
  for (std::size_t bit = 0; bit < good.size() * 8; ++bit) {
    SecureReceiver receiver(key_, 7);
    auto bad = good;
    bad[bit / 8] ^= static_cast<std::byte>(1U << (bit % 8));
    const ReceiveVerdict v = open(receiver, bad);
    if (bit >= 8 * 8) ++verdicts[v];  // past the framing
    ASSERT_NE(v, ReceiveVerdict::ok) << "bit " << bit;
    // Bytes 0..7 are magic, version, type, sizes: decode names those. After
    // them only a flip that makes a number infinite or NaN, the repeat count
    // impossible or a reserved byte non-zero is caught earlier.
    // A flip in the binding number (bytes 12..15) names a binding the receiver does not hold.
    const bool decode_catches = v == ReceiveVerdict::non_finite_value || v == ReceiveVerdict::bad_reserved ||
                                v == ReceiveVerdict::bad_payload_size || v == ReceiveVerdict::unbound;
    if (bit >= 8 * 8 && !decode_catches) {
      EXPECT_EQ(v, ReceiveVerdict::forged) << "bit " << bit;
    }
  }
  const std::size_t past_framing = (good.size() - 8) * 8;
  EXPECT_EQ(static_cast<std::size_t>(verdicts[ReceiveVerdict::forged] + verdicts[ReceiveVerdict::non_finite_value] +
                                     verdicts[ReceiveVerdict::bad_reserved] + verdicts[ReceiveVerdict::bad_payload_size] +
                                     verdicts[ReceiveVerdict::unbound]),
            past_framing);
  EXPECT_EQ(verdicts[ReceiveVerdict::unbound], 32);
  EXPECT_GT(verdicts[ReceiveVerdict::forged], 0);
}

TEST_F(SecureLink, AnotherKeysDatagramIsForged) {
  SecureReceiver receiver(key_, 7);
  EXPECT_EQ(open(receiver, sealed(key_of('x'), command(7, 1))), ReceiveVerdict::forged);
  EXPECT_EQ(receiver.counters().get(ReceiveVerdict::forged), 1u);
}

TEST_F(SecureLink, AForgedDatagramDoesNotMoveTheReplayWindow) {
  SecureReceiver receiver(key_, 7);
  ASSERT_EQ(open(receiver, seal(7, 1)), ReceiveVerdict::ok);
  // Had it counted, 2 and 3 would now be far below the window.
  EXPECT_EQ(open(receiver, sealed(key_of('x'), command(7, 1'000'000))), ReceiveVerdict::forged);
  EXPECT_EQ(open(receiver, seal(7, 3)), ReceiveVerdict::ok);
  EXPECT_EQ(open(receiver, seal(7, 2)), ReceiveVerdict::ok);
}

TEST_F(SecureLink, ReplaysAreRefusedAndReorderingWithinTheWindowIsAcceptedOnce) {
  SecureReceiver receiver(key_, 7);
  const auto first = seal(7, 1);
  ASSERT_EQ(open(receiver, first), ReceiveVerdict::ok);
  EXPECT_EQ(open(receiver, first), ReceiveVerdict::replayed);
  for (const std::uint64_t s : {4, 2, 3}) EXPECT_EQ(open(receiver, seal(7, s)), ReceiveVerdict::ok) << s;
  EXPECT_EQ(open(receiver, seal(7, 3)), ReceiveVerdict::replayed);
  ASSERT_EQ(open(receiver, seal(7, 5000)), ReceiveVerdict::ok);
  EXPECT_EQ(open(receiver, seal(7, 5000 - ReplayWindow::window_size)), ReceiveVerdict::too_old);
  EXPECT_EQ(open(receiver, seal(7, 5000 - ReplayWindow::window_size + 1)), ReceiveVerdict::ok);
}

TEST_F(SecureLink, ARebindStartsAFreshWindowAndTheOldBindingsDatagramsAreUnbound) {
  SecureReceiver receiver(key_, 7);
  std::vector<std::vector<std::byte>> recorded;
  for (std::uint64_t s = 1; s <= 5; ++s) {
    recorded.push_back(seal(7, s));
    ASSERT_EQ(open(receiver, recorded.back()), ReceiveVerdict::ok);
  }
  // A new handshake: another key and binding, numbers from wherever the sender stands.
  const LinkKey next = key_of('n');
  receiver.rebind(next.bytes(), 7, 99);
  for (const auto& r : recorded) EXPECT_EQ(open(receiver, r), ReceiveVerdict::unbound);
  Datagram d = command(7, 3);
  d.header.binding = 99;
  const auto bound = sealed(next, d);
  EXPECT_EQ(open(receiver, bound), ReceiveVerdict::ok);
  EXPECT_EQ(open(receiver, bound), ReceiveVerdict::replayed);
  // The right binding number under the old key: forged.
  Datagram old_key = command(7, 4);
  old_key.header.binding = 99;
  EXPECT_EQ(open(receiver, sealed(key_, old_key)), ReceiveVerdict::forged);
  EXPECT_EQ(receiver.counters().get(ReceiveVerdict::unbound), 5u);
}

TEST_F(SecureLink, APinnedReceiverRefusesOtherSessionsWithoutDisturbingItsWindow) {
  SecureReceiver receiver(key_, 7);
  for (std::uint64_t s = 1; s <= 3; ++s) ASSERT_EQ(open(receiver, seal(7, s)), ReceiveVerdict::ok);
  EXPECT_EQ(open(receiver, seal(8, 100, 50s)), ReceiveVerdict::wrong_session);
  EXPECT_EQ(open(receiver, seal(7, 2)), ReceiveVerdict::replayed);
  EXPECT_EQ(open(receiver, seal(7, 4)), ReceiveVerdict::ok);
  receiver.reset();
  EXPECT_EQ(open(receiver, seal(8, 101, 50s)), ReceiveVerdict::wrong_session);
  EXPECT_EQ(open(receiver, seal(7, 2)), ReceiveVerdict::ok);
}

TEST_F(SecureLink, ResetForgetsTheSequenceNumbersSeen) {
  SecureReceiver receiver(key_, 7);
  const auto d = seal(7, 1);
  ASSERT_EQ(open(receiver, d), ReceiveVerdict::ok);
  ASSERT_EQ(open(receiver, d), ReceiveVerdict::replayed);
  receiver.reset();
  EXPECT_EQ(open(receiver, d), ReceiveVerdict::ok);
}

TEST_F(SecureLink, CountersMatchWhatWasSentAndNameEveryReason) {
  SecureReceiver receiver(key_, 7);
  // 20 good, 3 unsigned, 4 forged, 5 replayed, 2 too old, 1 truncated, 1 bad magic.
  for (std::uint64_t s = 2000; s < 2020; ++s) ASSERT_EQ(open(receiver, seal(7, s)), ReceiveVerdict::ok);
  for (int i = 0; i < 3; ++i) (void)open(receiver, plain(command(7, 3000 + i), 0));
  for (int i = 0; i < 4; ++i) (void)open(receiver, sealed(key_of('x'), command(7, 3000 + i)));
  for (int i = 0; i < 5; ++i) (void)open(receiver, seal(7, 2000 + i));
  for (int i = 0; i < 2; ++i) (void)open(receiver, seal(7, 1 + i));
  (void)open(receiver, std::vector<std::byte>(10));
  auto bad_magic = seal(7, 3000);
  bad_magic[0] = std::byte{0};
  (void)open(receiver, bad_magic);

  const auto& c = receiver.counters();
  EXPECT_EQ(c.accepted(), 20u);
  EXPECT_EQ(c.refused(), 3u + 4 + 5 + 2 + 1 + 1);
  std::map<std::string, std::uint64_t> by_name;
  std::vector<std::string> names;
  c.for_each([&](std::string_view name, std::uint64_t n) {
    names.emplace_back(name);
    by_name[std::string(name)] = n;
  });
  EXPECT_EQ(names, (std::vector<std::string>{"truncated", "oversized", "bad_magic", "bad_version", "unknown_type",
                                             "bad_payload_size", "trailing_bytes", "bad_reserved", "bad_tag_size",
                                             "non_finite_value", "unsigned", "forged", "wrong_session", "replayed",
                                             "too_old", "no_handshake", "unbound", "wrong_nonce", "wrong_peer",
                                             "expired"}));
  EXPECT_EQ(by_name["unsigned"], 3u);
  EXPECT_EQ(by_name["forged"], 4u);
  EXPECT_EQ(by_name["replayed"], 5u);
  EXPECT_EQ(by_name["too_old"], 2u);
  EXPECT_EQ(by_name["truncated"], 1u);
  EXPECT_EQ(by_name["bad_magic"], 1u);
  EXPECT_EQ(by_name["unbound"], 0u);
}

TEST_F(SecureLink, CountersAreReadableWhileTheReceiverWorks) {
  SecureReceiver receiver(key_, 7);
  constexpr std::uint64_t sent = 2000;
  std::vector<std::vector<std::byte>> datagrams;
  for (std::uint64_t s = 1; s <= sent; ++s) datagrams.push_back(seal(7, s));
  std::atomic<bool> done{false};
  std::uint64_t last_seen = 0;
  bool went_back = false;
  std::thread reader([&] {
    while (!done.load(std::memory_order_acquire)) {
      const std::uint64_t now = receiver.counters().accepted() + receiver.counters().refused();
      went_back = went_back || now < last_seen;
      last_seen = now;
    }
  });
  Datagram d;
  for (const auto& bytes : datagrams) {
    (void)receiver.open(bytes, d);
    (void)receiver.open(bytes, d);
  }
  done.store(true, std::memory_order_release);
  reader.join();
  EXPECT_FALSE(went_back);
  EXPECT_EQ(receiver.counters().accepted(), sent);
  EXPECT_EQ(receiver.counters().get(ReceiveVerdict::replayed), sent);
}

}  // namespace
}  // namespace leadtime::wire
