#include "shared/protocol/link_key.hpp"

#include <fcntl.h>
#include <openssl/crypto.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>

#include "shared/core/error.hpp"

namespace leadtime::wire {
namespace {

// `more`: the file went on past max_size, so its exact size is not known.
std::string size_problem(std::size_t size, bool more) {
  const std::string at_most = std::to_string(LinkKey::max_size);
  if (more) {
    return "more than " + at_most + " bytes, at most " + at_most + " allowed (the file holds only the raw secret)";
  }
  if (size > LinkKey::max_size) return std::to_string(size) + " bytes, at most " + at_most + " allowed";
  return std::to_string(size) + " bytes, at least " + std::to_string(LinkKey::min_size) + " needed";
}

// Closes the descriptor however load() leaves.
struct FileDescriptor {
  int fd = -1;
  ~FileDescriptor() {
    if (fd >= 0) ::close(fd);
  }
};

}  // namespace

LinkKey LinkKey::load(const std::filesystem::path& file) {
  const std::string name = "link key '" + file.string() + "'";
  FileDescriptor f{::open(file.c_str(), O_RDONLY | O_CLOEXEC)};
  if (f.fd < 0) throw Error(name + ": cannot open: " + std::strerror(errno));
  // Read straight into the key's own buffer: no stdio buffer keeps a copy.
  LinkKey key;
  std::size_t size = 0;
  bool more = false;
  for (;;) {
    std::byte probe{};
    std::byte* const into = size < max_size ? key.bytes_.data() + size : &probe;
    const std::size_t room = size < max_size ? max_size - size : 1;
    const ::ssize_t n = ::read(f.fd, into, room);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw Error(name + ": cannot read: " + std::strerror(errno));
    }
    if (n == 0) break;
    if (into == &probe) {
      more = true;
      break;
    }
    size += static_cast<std::size_t>(n);
  }
  key.size_ = size;
  if (more || size < min_size) {
    std::string message = name + ": " + size_problem(size, more);
    if (!more) message += " (make one with: head -c 32 /dev/urandom > " + file.string() + ")";
    throw Error(message);
  }
  return key;
}

LinkKey::LinkKey(std::span<const std::byte> secret) {
  if (secret.size() < min_size || secret.size() > max_size) {
    throw Error("link key: " + size_problem(secret.size(), false));
  }
  std::memcpy(bytes_.data(), secret.data(), secret.size());
  size_ = secret.size();
}

LinkKey::~LinkKey() { wipe(); }

LinkKey::LinkKey(LinkKey&& other) noexcept : size_(other.size_) {
  std::memcpy(bytes_.data(), other.bytes_.data(), other.size_);
  other.wipe();
}

LinkKey& LinkKey::operator=(LinkKey&& other) noexcept {
  if (this != &other) {
    wipe();
    std::memcpy(bytes_.data(), other.bytes_.data(), other.size_);
    size_ = other.size_;
    other.wipe();
  }
  return *this;
}

void LinkKey::wipe() noexcept {
  // OPENSSL_cleanse, unlike memset, is not optimised away before destruction.
  OPENSSL_cleanse(bytes_.data(), bytes_.size());
  size_ = 0;
}

}  // namespace leadtime::wire
