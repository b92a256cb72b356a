#pragma once

// A folder of a test's own under the system's temporary folder, made empty
// at construction and removed with everything in it at the end; and a fresh
// database in it with every migration applied (LEADTIME_MIGRATIONS_DIR).

#include <unistd.h>

#include <filesystem>
#include <string>
#include <system_error>

#include "server/storage/database.hpp"
#include "server/storage/migrations.hpp"

namespace leadtime::testing {

class TempFolder {
 public:
  explicit TempFolder(const std::string& name)
      : path_(std::filesystem::temp_directory_path() / ("leadtime-" + name + "-" + std::to_string(::getpid()))) {
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempFolder() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  TempFolder(const TempFolder&) = delete;
  TempFolder& operator=(const TempFolder&) = delete;

  [[nodiscard]] const std::filesystem::path& path() const noexcept { return path_; }
  [[nodiscard]] std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

#ifdef LEADTIME_MIGRATIONS_DIR
// `file` made a database with the whole schema; returns its path as a string.
inline std::string migrated_database(const std::filesystem::path& file) {
  storage::Database db(file.string());
  (void)storage::apply_migrations(db, LEADTIME_MIGRATIONS_DIR);
  return file.string();
}
#endif

}  // namespace leadtime::testing
