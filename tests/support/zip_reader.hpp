#pragma once

// Reads a zip back for tests, with minizip's unzip (an independent reader):
// the entries' names, and an entry's bytes with its CRC checked.

#include <minizip/unzip.h>

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace leadtime::test {

class ZipReader {
 public:
  explicit ZipReader(const std::filesystem::path& path) : zip_(unzOpen64(path.c_str())) {
    if (zip_ == nullptr) throw std::runtime_error("cannot open zip " + path.string());
  }
  ~ZipReader() { unzClose(zip_); }
  ZipReader(const ZipReader&) = delete;
  ZipReader& operator=(const ZipReader&) = delete;

  [[nodiscard]] std::vector<std::string> names() {
    std::vector<std::string> out;
    for (int rc = unzGoToFirstFile(zip_); rc == UNZ_OK; rc = unzGoToNextFile(zip_)) {
      char name[512];
      unzGetCurrentFileInfo64(zip_, nullptr, name, sizeof name, nullptr, 0, nullptr, 0);
      out.emplace_back(name);
    }
    return out;
  }

  // Throws if the entry is missing or its bytes do not match its CRC.
  [[nodiscard]] std::string read(const std::string& name) {
    if (unzLocateFile(zip_, name.c_str(), 1) != UNZ_OK) throw std::runtime_error("no entry " + name);
    if (unzOpenCurrentFile(zip_) != UNZ_OK) throw std::runtime_error("cannot open entry " + name);
    std::string text;
    char buf[65536];
    int n = 0;
    while ((n = unzReadCurrentFile(zip_, buf, sizeof buf)) > 0) text.append(buf, static_cast<std::size_t>(n));
    const int closed = unzCloseCurrentFile(zip_);
    if (n < 0) throw std::runtime_error("entry " + name + ": inflate error " + std::to_string(n));
    if (closed != UNZ_OK) throw std::runtime_error("entry " + name + ": CRC mismatch");
    return text;
  }

 private:
  unzFile zip_;
};

}  // namespace leadtime::test
