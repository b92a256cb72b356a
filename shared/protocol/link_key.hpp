#pragma once

// The secret shared by session server and robot agent that signs every
// datagram between them (docs/wire-protocol.md). Held in a
// fixed buffer, never printed, and wiped when it goes away.

#include <array>
#include <cstddef>
#include <filesystem>
#include <span>

namespace leadtime::wire {

class LinkKey {
 public:
  static constexpr std::size_t min_size = 32;  // the HMAC-SHA-256 output size
  static constexpr std::size_t max_size = 1024;

  // Reads the file's raw bytes, all of them (a trailing newline is part of the
  // key). Throws leadtime::Error naming the file if it is missing, unreadable,
  // shorter than min_size or longer than max_size.
  [[nodiscard]] static LinkKey load(const std::filesystem::path& file);

  // Throws leadtime::Error if `secret` is shorter than min_size or longer than max_size.
  explicit LinkKey(std::span<const std::byte> secret);

  ~LinkKey();
  LinkKey(const LinkKey&) = delete;
  LinkKey& operator=(const LinkKey&) = delete;
  // A moved-from key is empty and signs nothing.
  LinkKey(LinkKey&& other) noexcept;
  LinkKey& operator=(LinkKey&& other) noexcept;

  [[nodiscard]] std::span<const std::byte> bytes() const noexcept { return {bytes_.data(), size_}; }
  [[nodiscard]] std::size_t size() const noexcept { return size_; }

 private:
  LinkKey() noexcept = default;
  void wipe() noexcept;

  std::array<std::byte, max_size> bytes_{};
  std::size_t size_ = 0;
};

}  // namespace leadtime::wire
