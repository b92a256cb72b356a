#pragma once

#include <bit>
#include <cstddef>
#include <cstdint>
#include <span>

namespace leadtime::wire {

// Big-endian (network order) field writer over a caller's buffer. The caller
// sizes the buffer first; a write past the end is refused and remembered.
class ByteWriter {
 public:
  explicit ByteWriter(std::span<std::byte> out) noexcept : out_(out) {}

  void u8(std::uint8_t v) noexcept { put(v, 1); }
  void u16(std::uint16_t v) noexcept { put(v, 2); }
  void u32(std::uint32_t v) noexcept { put(v, 4); }
  void u64(std::uint64_t v) noexcept { put(v, 8); }
  void i64(std::int64_t v) noexcept { put(static_cast<std::uint64_t>(v), 8); }
  void f64(double v) noexcept { put(std::bit_cast<std::uint64_t>(v), 8); }
  void zeros(std::size_t n) noexcept {
    for (std::size_t i = 0; i < n; ++i) u8(0);
  }
  void bytes(std::span<const std::byte> b) noexcept {
    for (const std::byte x : b) u8(std::to_integer<std::uint8_t>(x));
  }

  [[nodiscard]] std::size_t size() const noexcept { return pos_; }
  [[nodiscard]] bool ok() const noexcept { return ok_; }

 private:
  void put(std::uint64_t v, std::size_t n) noexcept {
    if (!ok_ || pos_ + n > out_.size()) {
      ok_ = false;
      return;
    }
    for (std::size_t i = 0; i < n; ++i) {
      out_[pos_ + i] = static_cast<std::byte>(v >> (8 * (n - 1 - i)));
    }
    pos_ += n;
  }

  std::span<std::byte> out_;
  std::size_t pos_ = 0;
  bool ok_ = true;
};

// Big-endian field reader; reading past the end yields zeros and clears ok().
class ByteReader {
 public:
  explicit ByteReader(std::span<const std::byte> in) noexcept : in_(in) {}

  [[nodiscard]] std::uint8_t u8() noexcept { return static_cast<std::uint8_t>(get(1)); }
  [[nodiscard]] std::uint16_t u16() noexcept { return static_cast<std::uint16_t>(get(2)); }
  [[nodiscard]] std::uint32_t u32() noexcept { return static_cast<std::uint32_t>(get(4)); }
  [[nodiscard]] std::uint64_t u64() noexcept { return get(8); }
  [[nodiscard]] std::int64_t i64() noexcept { return static_cast<std::int64_t>(get(8)); }
  [[nodiscard]] double f64() noexcept { return std::bit_cast<double>(get(8)); }
  void bytes(std::span<std::byte> out) noexcept {
    for (std::byte& x : out) x = static_cast<std::byte>(get(1));
  }

  [[nodiscard]] std::size_t position() const noexcept { return pos_; }
  [[nodiscard]] bool ok() const noexcept { return ok_; }

 private:
  std::uint64_t get(std::size_t n) noexcept {
    if (!ok_ || pos_ + n > in_.size()) {
      ok_ = false;
      return 0;
    }
    std::uint64_t v = 0;
    for (std::size_t i = 0; i < n; ++i) {
      v = (v << 8) | static_cast<std::uint8_t>(in_[pos_ + i]);
    }
    pos_ += n;
    return v;
  }

  std::span<const std::byte> in_;
  std::size_t pos_ = 0;
  bool ok_ = true;
};

}  // namespace leadtime::wire
