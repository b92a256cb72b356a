#include "shared/protocol/bridge_wire.hpp"

#include <cmath>

#include "shared/protocol/byte_io.hpp"

namespace leadtime::bridge_wire {
namespace {

constexpr double max_position_m = 10.0;
constexpr double max_speed_mps = 100.0;
constexpr double max_gain = 1e7;

void put(wire::ByteWriter& w, const Vec3& v) noexcept {
  w.f64(v.x);
  w.f64(v.y);
  w.f64(v.z);
}

Vec3 get_vec(wire::ByteReader& r) noexcept {
  Vec3 v;
  v.x = r.f64();
  v.y = r.f64();
  v.z = r.f64();
  return v;
}

bool finite(const Vec3& v) noexcept { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }
bool within(const Vec3& v, double limit) noexcept {
  return std::abs(v.x) <= limit && std::abs(v.y) <= limit && std::abs(v.z) <= limit;
}

void put_body(wire::ByteWriter& w, const DeviceFrame& d) noexcept {
  w.u64(d.sequence);
  w.i64(d.device_time.count());
  put(w, d.position_m);
  put(w, d.velocity_mps);
  w.u32(d.buttons);
  w.u32(d.flags);
}

void put_body(wire::ByteWriter& w, const HandleFrame& h) noexcept {
  w.u64(h.device_sequence);
  w.i64(h.server_time.count());
  put(w, h.position_m);
  put(w, h.velocity_mps);
  w.f64(h.stiffness_n_per_m);
  w.f64(h.damping_n_s_per_m);
  put(w, h.environment_force_n);
  w.u32(h.flags);
}

DecodeError get_body(wire::ByteReader& r, DeviceFrame& d) noexcept {
  d.sequence = r.u64();
  d.device_time = std::chrono::nanoseconds{r.i64()};
  d.position_m = get_vec(r);
  d.velocity_mps = get_vec(r);
  d.buttons = r.u32();
  d.flags = r.u32();
  if (!finite(d.position_m) || !finite(d.velocity_mps)) return DecodeError::non_finite_value;
  if (!within(d.position_m, max_position_m) || !within(d.velocity_mps, max_speed_mps)) return DecodeError::out_of_range;
  return DecodeError::ok;
}

DecodeError get_body(wire::ByteReader& r, HandleFrame& h) noexcept {
  h.device_sequence = r.u64();
  h.server_time = std::chrono::nanoseconds{r.i64()};
  h.position_m = get_vec(r);
  h.velocity_mps = get_vec(r);
  h.stiffness_n_per_m = r.f64();
  h.damping_n_s_per_m = r.f64();
  h.environment_force_n = get_vec(r);
  h.flags = r.u32();
  if (!finite(h.position_m) || !finite(h.velocity_mps) || !finite(h.environment_force_n) ||
      !std::isfinite(h.stiffness_n_per_m) || !std::isfinite(h.damping_n_s_per_m)) {
    return DecodeError::non_finite_value;
  }
  if (!within(h.position_m, max_position_m) || !within(h.velocity_mps, max_speed_mps) || h.stiffness_n_per_m < 0.0 ||
      h.damping_n_s_per_m < 0.0 || h.stiffness_n_per_m > max_gain || h.damping_n_s_per_m > max_gain) {
    return DecodeError::out_of_range;
  }
  return DecodeError::ok;
}

template <typename F>
DecodeError decode_as(std::span<const std::byte> in, Frame& out) noexcept {
  if (in.size() < prefix_size + F::body_size) return DecodeError::truncated;
  if (in.size() > prefix_size + F::body_size) return DecodeError::trailing_bytes;
  wire::ByteReader r(in.subspan(prefix_size));
  F f;
  const DecodeError e = get_body(r, f);
  if (e == DecodeError::ok) out = f;
  return e;
}

}  // namespace

std::string_view to_string(DecodeError e) noexcept {
  switch (e) {
    case DecodeError::ok: return "ok";
    case DecodeError::truncated: return "truncated";
    case DecodeError::trailing_bytes: return "trailing bytes";
    case DecodeError::bad_magic: return "bad magic (not a Leadtime bridge frame)";
    case DecodeError::bad_version: return "unsupported bridge protocol version";
    case DecodeError::unknown_type: return "unknown frame type";
    case DecodeError::non_finite_value: return "NaN or infinity in a number field";
    case DecodeError::out_of_range: return "a value out of any device's range";
  }
  return "unknown error";
}

std::size_t encode(const Frame& f, std::span<std::byte> out) noexcept {
  return std::visit(
      [&](const auto& frame) -> std::size_t {
        using F = std::decay_t<decltype(frame)>;
        if (out.size() < prefix_size + F::body_size) return 0;
        wire::ByteWriter w(out);
        w.u16(magic);
        w.u8(version);
        w.u8(static_cast<std::uint8_t>(F::type));
        put_body(w, frame);
        return w.ok() ? w.size() : 0;
      },
      f);
}

DecodeError decode(std::span<const std::byte> in, Frame& out) noexcept {
  if (in.size() < prefix_size) return DecodeError::truncated;
  wire::ByteReader r(in);
  if (r.u16() != magic) return DecodeError::bad_magic;
  if (r.u8() != version) return DecodeError::bad_version;
  switch (static_cast<FrameType>(r.u8())) {
    case FrameType::device: return decode_as<DeviceFrame>(in, out);
    case FrameType::handle: return decode_as<HandleFrame>(in, out);
  }
  return DecodeError::unknown_type;
}

}  // namespace leadtime::bridge_wire
