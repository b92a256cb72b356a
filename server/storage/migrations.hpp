#pragma once

// Schema migrations: numbered files `NNNN_name.sql` in one folder. Each missing
// one is applied in its own transaction together with its row in
// `schema_version`, so a failing file leaves the database as it was before it.

#include <filesystem>
#include <string>
#include <vector>

#include "server/storage/database.hpp"

namespace leadtime::storage {

struct MigrationFile {
  int version = 0;
  std::string name;  // file name, e.g. "0001_initial.sql"
  std::filesystem::path path;
};

struct MigrationResult {
  int schema_version = 0;               // after the run
  std::vector<std::string> applied;     // file names applied by this run
};

// Lists and checks the folder's migration files, in version order. Throws
// leadtime::Error naming the folder or the offending file (bad name,
// duplicate version).
[[nodiscard]] std::vector<MigrationFile> list_migrations(const std::filesystem::path& folder);

// Applies the missing migrations. Throws leadtime::Error naming the file that
// failed and SQLite's reason, after rolling that file back.
MigrationResult apply_migrations(Database& db, const std::filesystem::path& folder);

// The highest applied version, 0 for a new database.
[[nodiscard]] int schema_version(Database& db);

}  // namespace leadtime::storage
