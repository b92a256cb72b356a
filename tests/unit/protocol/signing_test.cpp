#include "shared/protocol/signing.hpp"

#include <gtest/gtest.h>

#include <array>
#include <string_view>
#include <vector>

#include "shared/protocol/wire.hpp"

namespace leadtime::wire {
namespace {

using namespace std::chrono_literals;

std::vector<std::byte> from_hex(std::string_view hex) {
  std::vector<std::byte> out;
  for (std::size_t i = 0; i + 1 < hex.size(); i += 2) {
    out.push_back(static_cast<std::byte>(std::stoi(std::string(hex.substr(i, 2)), nullptr, 16)));
  }
  return out;
}

std::span<const std::byte> as_bytes(std::string_view s) { return std::as_bytes(std::span(s.data(), s.size())); }

LinkKey key_of(char fill) { return LinkKey(std::vector<std::byte>(32, static_cast<std::byte>(fill))); }

// A drive command encoded with room for a signature, not yet signed.
std::vector<std::byte> unsigned_command(std::uint64_t sequence = 9) {
  Datagram d;
  d.header = {MessageType::drive_command, 7, sequence, 1'000'000'000ns, signature_size};
  d.payload = DriveCommand{1'100'000'000ns, 1.0, -0.5};
  std::vector<std::byte> buf(max_datagram_size);
  buf.resize(encode(d, buf));
  return buf;
}

std::vector<std::byte> signed_command(const LinkKey& key, std::uint64_t sequence = 9) {
  auto buf = unsigned_command(sequence);
  EXPECT_TRUE(sign(key, buf));
  return buf;
}

bool verifies(const LinkKey& key, std::span<const std::byte> datagram) {
  return verify(key, datagram.first(datagram.size() - signature_size), datagram.last(signature_size));
}

// RFC 4231 test cases 6 and 7 (the only ones with keys of at least 32 bytes):
// a 131-byte key of 0xaa, and the first 128 bits of HMAC-SHA-256.
TEST(SigningRfc4231, TestCaseSixMatchesTheFirst128Bits) {
  const LinkKey key(std::vector<std::byte>(131, std::byte{0xaa}));
  const auto data = as_bytes("Test Using Larger Than Block-Size Key - Hash Key First");
  const auto mac = from_hex("60e431591ee0b67f0d8a26aacbf5b77f8e0bc6213728c5140546040f0ee37f54");
  EXPECT_TRUE(verify(key, data, std::span(mac).first(16)));
  // The truncation keeps the leading half, not the trailing one.
  EXPECT_FALSE(verify(key, data, std::span(mac).last(16)));
}

TEST(SigningRfc4231, TestCaseSevenMatchesTheFirst128Bits) {
  const LinkKey key(std::vector<std::byte>(131, std::byte{0xaa}));
  const auto data = as_bytes(
      "This is a test using a larger than block-size key and a larger than block-size data. The key needs to be "
      "hashed before being used by the HMAC algorithm.");
  const auto mac = from_hex("9b09ffa71b942fcb27635fbcd5b0e944bfdc63644f0713938a7f51535c3a35e2");
  EXPECT_TRUE(verify(key, data, std::span(mac).first(16)));
}

TEST(SigningRoundTrip, ASignedDatagramVerifies) {
  const LinkKey key = key_of('k');
  const auto buf = signed_command(key);
  ASSERT_EQ(buf.size(), header_size + DriveCommand::wire_size + signature_size);
  EXPECT_TRUE(verifies(key, buf));
  // Signing changes only the tag room.
  const auto plain = unsigned_command();
  EXPECT_TRUE(std::equal(plain.begin(), plain.end() - signature_size, buf.begin()));
  EXPECT_NE(std::vector<std::byte>(buf.end() - signature_size, buf.end()),
            std::vector<std::byte>(signature_size, std::byte{0}));
}

TEST(SigningRoundTrip, TagsDifferWithTheBytesAndRepeatForTheSameBytes) {
  const LinkKey key = key_of('k');
  EXPECT_EQ(signed_command(key, 1), signed_command(key, 1));
  const auto a = signed_command(key, 1);
  const auto b = signed_command(key, 2);
  EXPECT_FALSE(std::equal(a.end() - signature_size, a.end(), b.end() - signature_size));
}

TEST(SigningRejects, EverySingleBitFlipInHeaderPayloadOrTag) {
  const LinkKey key = key_of('k');
  const auto good = signed_command(key);
  int accepted = 0;
  for (std::size_t bit = 0; bit < good.size() * 8; ++bit) {
    auto bad = good;
    bad[bit / 8] ^= static_cast<std::byte>(1U << (bit % 8));
    if (verifies(key, bad)) {
      ++accepted;
      ADD_FAILURE() << "flipping bit " << bit << " went unnoticed";
    }
  }
  EXPECT_EQ(accepted, 0) << "of " << good.size() * 8 << " flips";
}

TEST(SigningRejects, AnotherKey) {
  const auto buf = signed_command(key_of('k'));
  EXPECT_FALSE(verifies(key_of('K'), buf));
  // Keys differing only in length: HMAC pads short keys with zeros, so a
  // trailing zero byte would be the same key; a trailing 'k' is not.
  EXPECT_FALSE(verifies(LinkKey(std::vector<std::byte>(33, std::byte{'k'})), buf));
}

TEST(SigningRejects, ATagOfTheWrongLength) {
  const LinkKey key = key_of('k');
  const auto buf = signed_command(key);
  const auto body = std::span(buf).first(buf.size() - signature_size);
  EXPECT_FALSE(verify(key, body, std::span(buf).last(signature_size - 1)));
  EXPECT_FALSE(verify(key, std::span(buf).first(buf.size() - signature_size - 1),
                      std::span(buf).last(signature_size + 1)));
  EXPECT_FALSE(verify(key, body, {}));
}

TEST(SigningRefuses, ADatagramWithoutRoomForTheTag) {
  const LinkKey key = key_of('k');
  Datagram d;
  d.payload = DriveCommand{};
  std::vector<std::byte> buf(max_datagram_size);
  buf.resize(encode(d, buf));  // tag size 0
  EXPECT_FALSE(sign(key, buf));
  d.header.tag_size = signature_size * 2;
  buf.resize(max_datagram_size);
  buf.resize(encode(d, buf));
  EXPECT_FALSE(sign(key, buf));
  std::array<std::byte, header_size> too_short{};
  too_short[4] = std::byte{signature_size};
  EXPECT_FALSE(sign(key, too_short));
}

TEST(SigningRefuses, AnEmptyMovedFromKey) {
  LinkKey key = key_of('k');
  const auto good = signed_command(key);
  const LinkKey taken(std::move(key));
  auto buf = unsigned_command();
  EXPECT_FALSE(sign(key, buf));  // NOLINT(bugprone-use-after-move): the empty key is the point
  EXPECT_FALSE(verifies(key, good));
  EXPECT_TRUE(verifies(taken, good));
}

}  // namespace
}  // namespace leadtime::wire
