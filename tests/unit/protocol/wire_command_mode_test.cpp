#include "shared/protocol/wire.hpp"

#include <gtest/gtest.h>

#include <array>

namespace leadtime::wire {
namespace {

using namespace std::chrono_literals;

// Byte offsets in the datagram: the payload starts after the 28-byte header;
// earlier_count sits after exec time, speed, curvature and sequence.
constexpr std::size_t earlier_count_at = header_size + 32;
constexpr std::size_t mode_at = earlier_count_at + 1;

Datagram spin_datagram() {
  Datagram d;
  d.header = {MessageType::drive_command, 7, 99, 1s, 0};
  DriveCommand c{2s, 0.7, 3.0, 12, 1, CommandMode::spin, 1.25, {}};
  c.earlier[0] = CommandEntry{11, 1950ms, 0.5, 0.25, CommandMode::arc, 0.0};
  d.payload = c;
  return d;
}

TEST(WireCommandMode, ASpinTravelsAsItsTurnRateWithNoSpeed) {
  std::array<std::byte, max_datagram_size> buf{};
  const std::size_t n = encode(spin_datagram(), buf);
  ASSERT_EQ(n, header_size + DriveCommand::wire_size);
  EXPECT_EQ(buf[mode_at], std::byte{1});
  EXPECT_EQ(buf[mode_at + 1], std::byte{0});  // the earlier command is an arc
  Datagram back;
  ASSERT_EQ(decode(std::span<const std::byte>(buf.data(), n), back), DecodeError::ok);
  const auto& c = std::get<DriveCommand>(back.payload);
  EXPECT_EQ(c.mode, CommandMode::spin);
  EXPECT_EQ(c.turn_rate_radps, 1.25);
  EXPECT_EQ(c.speed_mps, 0.0);
  EXPECT_EQ(c.curvature_per_m, 0.0);
  EXPECT_EQ(c.earlier[0].mode, CommandMode::arc);
  EXPECT_EQ(c.earlier[0].speed_mps, 0.5);
  EXPECT_EQ(c.earlier[0].curvature_per_m, 0.25);
}

TEST(WireCommandMode, RepeatedSpinsKeepTheirMode) {
  Datagram d = spin_datagram();
  auto& c = std::get<DriveCommand>(d.payload);
  c.earlier[0] = CommandEntry{11, 1950ms, 0.0, 0.0, CommandMode::spin, -0.75};
  std::array<std::byte, max_datagram_size> buf{};
  const std::size_t n = encode(d, buf);
  Datagram back;
  ASSERT_EQ(decode(std::span<const std::byte>(buf.data(), n), back), DecodeError::ok);
  const auto& e = std::get<DriveCommand>(back.payload).earlier[0];
  EXPECT_EQ(e.mode, CommandMode::spin);
  EXPECT_EQ(e.turn_rate_radps, -0.75);
}

TEST(WireCommandMode, AnUnknownModeIsRefused) {
  std::array<std::byte, max_datagram_size> buf{};
  const std::size_t n = encode(spin_datagram(), buf);
  for (std::size_t at = mode_at; at < mode_at + 4; ++at) {
    auto bad = buf;
    bad[at] = std::byte{2};
    Datagram back;
    EXPECT_EQ(decode(std::span<const std::byte>(bad.data(), n), back), DecodeError::bad_reserved) << "byte " << at;
  }
}

}  // namespace
}  // namespace leadtime::wire
