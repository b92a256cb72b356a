#include "shared/protocol/bridge_wire.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "tests/support/byte_literals.hpp"

namespace leadtime::bridge_wire {
namespace {

using namespace std::chrono_literals;

using testing::bytes;

// Written out by hand from the layout in bridge_wire.hpp (big-endian).
const std::vector<std::byte> golden_device = bytes({
    0x4C, 0x42, 0x01, 0x01,                          // magic "LB", version 1, type device
    0x01, 0x02, 0x03, 0x04, 0x05, 0x06, 0x07, 0x08,  // sequence
    0x00, 0x00, 0x00, 0x00, 0x3B, 0x9A, 0xCA, 0x00,  // device time 1 s
    0x3F, 0xF0, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // position x 1.0
    0xBF, 0xE0, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  //          y -0.5
    0x3F, 0xD0, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  //          z 0.25
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // velocity x 0
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  //          y 0
    0x40, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  //          z 2.0
    0x00, 0x00, 0x00, 0x05,                          // buttons 0 and 2
    0x00, 0x00, 0x00, 0x03});                        // engaged | simulated

const std::vector<std::byte> golden_handle = bytes({
    0x4C, 0x42, 0x01, 0x02,                          // magic, version, type handle
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x2A,  // answers device frame 42
    0x00, 0x00, 0x00, 0x00, 0x95, 0x02, 0xF9, 0x00,  // server time 2.5 s
    0x3F, 0xE0, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // position 0.5
    0x3F, 0xC0, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  //          0.125
    0xBF, 0xF0, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  //          -1.0
    0x3F, 0xB0, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // velocity 0.0625
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  //          0
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  //          0
    0x40, 0x79, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // stiffness 400 N/m
    0x40, 0x10, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // damping 4 N·s/m
    0x3F, 0xF8, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  // environment force 1.5
    0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  //                   0
    0xC0, 0x08, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00,  //                   -3.0
    0x00, 0x00, 0x00, 0x01});                        // handle_active

DeviceFrame golden_device_frame() {
  DeviceFrame d;
  d.sequence = 0x0102030405060708ULL;
  d.device_time = 1s;
  d.position_m = {1.0, -0.5, 0.25};
  d.velocity_mps = {0.0, 0.0, 2.0};
  d.buttons = 0b101;
  d.flags = device_engaged | device_simulated;
  return d;
}

HandleFrame golden_handle_frame() {
  HandleFrame h;
  h.device_sequence = 42;
  h.server_time = 2500ms;
  h.position_m = {0.5, 0.125, -1.0};
  h.velocity_mps = {0.0625, 0.0, 0.0};
  h.stiffness_n_per_m = 400.0;
  h.damping_n_s_per_m = 4.0;
  h.environment_force_n = {1.5, 0.0, -3.0};
  h.flags = handle_active;
  return h;
}

std::vector<std::byte> encoded(const Frame& f) {
  std::vector<std::byte> out(max_frame_size);
  out.resize(encode(f, out));
  return out;
}

bool same(const Vec3& a, const Vec3& b) { return a.x == b.x && a.y == b.y && a.z == b.z; }

TEST(BridgeWire, FramesHaveTheDocumentedSizes) {
  EXPECT_EQ(prefix_size + DeviceFrame::body_size, 76u);
  EXPECT_EQ(prefix_size + HandleFrame::body_size, 112u);
  EXPECT_EQ(max_frame_size, 112u);
  EXPECT_EQ(golden_device.size(), 76u);
  EXPECT_EQ(golden_handle.size(), 112u);
}

TEST(BridgeWire, EncodesTheGoldenBytes) {
  EXPECT_EQ(encoded(golden_device_frame()), golden_device);
  EXPECT_EQ(encoded(golden_handle_frame()), golden_handle);
}

TEST(BridgeWire, DecodesTheGoldenBytes) {
  Frame f;
  ASSERT_EQ(decode(golden_device, f), DecodeError::ok);
  const auto* d = std::get_if<DeviceFrame>(&f);
  ASSERT_NE(d, nullptr);
  EXPECT_EQ(d->sequence, 0x0102030405060708ULL);
  EXPECT_EQ(d->device_time, 1s);
  EXPECT_TRUE(same(d->position_m, {1.0, -0.5, 0.25}));
  EXPECT_TRUE(same(d->velocity_mps, {0.0, 0.0, 2.0}));
  EXPECT_EQ(d->buttons, 5u);
  EXPECT_EQ(d->flags, device_engaged | device_simulated);

  ASSERT_EQ(decode(golden_handle, f), DecodeError::ok);
  const auto* h = std::get_if<HandleFrame>(&f);
  ASSERT_NE(h, nullptr);
  EXPECT_EQ(h->device_sequence, 42u);
  EXPECT_EQ(h->server_time, 2500ms);
  EXPECT_TRUE(same(h->position_m, {0.5, 0.125, -1.0}));
  EXPECT_TRUE(same(h->velocity_mps, {0.0625, 0.0, 0.0}));
  EXPECT_EQ(h->stiffness_n_per_m, 400.0);
  EXPECT_EQ(h->damping_n_s_per_m, 4.0);
  EXPECT_TRUE(same(h->environment_force_n, {1.5, 0.0, -3.0}));
  EXPECT_EQ(h->flags, handle_active);
}

TEST(BridgeWire, SeededRandomFramesRoundTripExactly) {
  std::mt19937_64 rng(20261212);
  std::uniform_real_distribution<double> pos(-10.0, 10.0), vel(-100.0, 100.0), gain(0.0, 1e7), force(-1e3, 1e3);
  const auto vec = [&](auto& dist) { return Vec3{dist(rng), dist(rng), dist(rng)}; };
  for (int i = 0; i < 2000; ++i) {
    DeviceFrame d;
    d.sequence = rng();
    d.device_time = std::chrono::nanoseconds(static_cast<std::int64_t>(rng()));
    d.position_m = vec(pos);
    d.velocity_mps = vec(vel);
    d.buttons = static_cast<std::uint32_t>(rng());
    d.flags = static_cast<std::uint32_t>(rng());
    Frame back;
    ASSERT_EQ(decode(encoded(d), back), DecodeError::ok);
    const auto& d2 = std::get<DeviceFrame>(back);
    EXPECT_EQ(d2.sequence, d.sequence);
    EXPECT_EQ(d2.device_time, d.device_time);
    EXPECT_TRUE(same(d2.position_m, d.position_m));
    EXPECT_TRUE(same(d2.velocity_mps, d.velocity_mps));
    EXPECT_EQ(d2.buttons, d.buttons);
    EXPECT_EQ(d2.flags, d.flags);

    HandleFrame h;
    h.device_sequence = rng();
    h.server_time = std::chrono::nanoseconds(static_cast<std::int64_t>(rng()));
    h.position_m = vec(pos);
    h.velocity_mps = vec(vel);
    h.stiffness_n_per_m = gain(rng);
    h.damping_n_s_per_m = gain(rng);
    h.environment_force_n = vec(force);
    h.flags = static_cast<std::uint32_t>(rng());
    ASSERT_EQ(decode(encoded(h), back), DecodeError::ok);
    const auto& h2 = std::get<HandleFrame>(back);
    EXPECT_EQ(h2.device_sequence, h.device_sequence);
    EXPECT_EQ(h2.server_time, h.server_time);
    EXPECT_TRUE(same(h2.position_m, h.position_m));
    EXPECT_TRUE(same(h2.velocity_mps, h.velocity_mps));
    EXPECT_EQ(h2.stiffness_n_per_m, h.stiffness_n_per_m);
    EXPECT_EQ(h2.damping_n_s_per_m, h.damping_n_s_per_m);
    EXPECT_TRUE(same(h2.environment_force_n, h.environment_force_n));
    EXPECT_EQ(h2.flags, h.flags);
  }
}

TEST(BridgeWire, EncodeRefusesASmallBuffer) {
  std::vector<std::byte> out(75);
  EXPECT_EQ(encode(golden_device_frame(), out), 0u);
  out.resize(76);
  EXPECT_EQ(encode(golden_device_frame(), out), 76u);
  out.resize(111);
  EXPECT_EQ(encode(golden_handle_frame(), out), 0u);
}

DecodeError decode_bytes(const std::vector<std::byte>& in) {
  Frame f;
  return decode(in, f);
}

TEST(BridgeWire, TruncatedFramesAreRefused) {
  EXPECT_EQ(decode_bytes({}), DecodeError::truncated);
  EXPECT_EQ(decode_bytes(bytes({0x4C, 0x42, 0x01})), DecodeError::truncated) << "shorter than the prefix";
  auto d = golden_device;
  d.pop_back();
  EXPECT_EQ(decode_bytes(d), DecodeError::truncated) << "one byte short of a device frame";
  auto h = golden_handle;
  h.resize(76);  // a device frame's length with a handle frame's type
  EXPECT_EQ(decode_bytes(h), DecodeError::truncated);
}

TEST(BridgeWire, TrailingBytesAreRefused) {
  auto d = golden_device;
  d.push_back(std::byte{0});
  EXPECT_EQ(decode_bytes(d), DecodeError::trailing_bytes);
  auto h = golden_handle;
  h.push_back(std::byte{0});
  EXPECT_EQ(decode_bytes(h), DecodeError::trailing_bytes);
}

TEST(BridgeWire, ForeignMagicVersionAndTypeAreRefused) {
  auto m = golden_device;
  m[1] = std::byte{0x54};  // "LT", the agent protocol's magic
  EXPECT_EQ(decode_bytes(m), DecodeError::bad_magic);
  auto v = golden_device;
  v[2] = std::byte{2};
  EXPECT_EQ(decode_bytes(v), DecodeError::bad_version);
  for (const unsigned type : {0u, 3u, 255u}) {
    auto t = golden_device;
    t[3] = static_cast<std::byte>(type);
    EXPECT_EQ(decode_bytes(t), DecodeError::unknown_type) << "type " << type;
  }
}

// Overwrites the f64 at `offset` of a golden frame.
std::vector<std::byte> with_f64(std::vector<std::byte> frame, std::size_t offset, double value) {
  const auto bits = std::bit_cast<std::uint64_t>(value);
  for (std::size_t i = 0; i < 8; ++i) frame[offset + i] = static_cast<std::byte>(bits >> (8 * (7 - i)));
  return frame;
}

TEST(BridgeWire, NonFiniteNumbersAreRefused) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(decode_bytes(with_f64(golden_device, 20, nan)), DecodeError::non_finite_value) << "position x";
  EXPECT_EQ(decode_bytes(with_f64(golden_device, 60, -inf)), DecodeError::non_finite_value) << "velocity z";
  EXPECT_EQ(decode_bytes(with_f64(golden_handle, 28, nan)), DecodeError::non_finite_value) << "position y";
  EXPECT_EQ(decode_bytes(with_f64(golden_handle, 68, inf)), DecodeError::non_finite_value) << "stiffness";
  EXPECT_EQ(decode_bytes(with_f64(golden_handle, 76, nan)), DecodeError::non_finite_value) << "damping";
  EXPECT_EQ(decode_bytes(with_f64(golden_handle, 100, nan)), DecodeError::non_finite_value) << "environment z";
}

TEST(BridgeWire, ImpossibleValuesAreRefused) {
  EXPECT_EQ(decode_bytes(with_f64(golden_device, 20, 10.5)), DecodeError::out_of_range) << "11 m away";
  EXPECT_EQ(decode_bytes(with_f64(golden_device, 20, 10.0)), DecodeError::ok) << "10 m is the limit";
  EXPECT_EQ(decode_bytes(with_f64(golden_device, 44, -101.0)), DecodeError::out_of_range) << "velocity";
  EXPECT_EQ(decode_bytes(with_f64(golden_handle, 36, -10.5)), DecodeError::out_of_range) << "handle position z";
  EXPECT_EQ(decode_bytes(with_f64(golden_handle, 44, 100.5)), DecodeError::out_of_range) << "handle velocity";
  EXPECT_EQ(decode_bytes(with_f64(golden_handle, 68, -1.0)), DecodeError::out_of_range) << "negative stiffness";
  EXPECT_EQ(decode_bytes(with_f64(golden_handle, 76, -0.1)), DecodeError::out_of_range) << "negative damping";
  EXPECT_EQ(decode_bytes(with_f64(golden_handle, 68, 2e7)), DecodeError::out_of_range) << "absurd stiffness";
}

TEST(BridgeWire, ARefusedFrameLeavesTheOutputAlone) {
  Frame f = golden_handle_frame();
  EXPECT_EQ(decode(with_f64(golden_device, 20, 11.0), f), DecodeError::out_of_range);
  ASSERT_TRUE(std::holds_alternative<HandleFrame>(f));
  EXPECT_EQ(std::get<HandleFrame>(f).device_sequence, 42u);
}

TEST(BridgeWire, EveryErrorHasItsOwnText) {
  const DecodeError all[] = {DecodeError::ok,          DecodeError::truncated,       DecodeError::trailing_bytes,
                             DecodeError::bad_magic,   DecodeError::bad_version,     DecodeError::unknown_type,
                             DecodeError::non_finite_value, DecodeError::out_of_range};
  std::vector<std::string_view> seen;
  for (const auto e : all) {
    const auto text = to_string(e);
    EXPECT_FALSE(text.empty());
    EXPECT_NE(text, "unknown error");
    for (const auto s : seen) EXPECT_NE(text, s);
    seen.push_back(text);
  }
}

}  // namespace
}  // namespace leadtime::bridge_wire
