#include "server/storage/migrations.hpp"

#include <algorithm>
#include <fstream>
#include <regex>
#include <sstream>

#include "shared/core/error.hpp"

namespace leadtime::storage {
namespace {

std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("migration '" + path.string() + "': cannot read the file");
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

void ensure_version_table(Database& db) {
  db.exec(
      "CREATE TABLE IF NOT EXISTS schema_version ("
      "  version INTEGER PRIMARY KEY,"
      "  name TEXT NOT NULL,"
      "  applied_at TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ','now')))",
      "creating schema_version");
}

}  // namespace

std::vector<MigrationFile> list_migrations(const std::filesystem::path& folder) {
  std::error_code ec;
  if (!std::filesystem::is_directory(folder, ec)) {
    throw Error("migrations folder '" + folder.string() + "' does not exist or is not a folder");
  }
  static const std::regex pattern(R"(^(\d{4})_[a-z0-9_]+\.sql$)");
  std::vector<MigrationFile> files;
  for (const auto& entry : std::filesystem::directory_iterator(folder)) {
    const std::string name = entry.path().filename().string();
    if (entry.path().extension() != ".sql") continue;
    std::smatch m;
    if (!std::regex_match(name, m, pattern)) {
      throw Error("migration '" + entry.path().string() +
                  "': name must be NNNN_lowercase_words.sql, e.g. 0002_add_trials.sql");
    }
    files.push_back({std::stoi(m[1].str()), name, entry.path()});
  }
  std::sort(files.begin(), files.end(), [](const auto& a, const auto& b) { return a.version < b.version; });
  for (std::size_t i = 0; i < files.size(); ++i) {
    if (files[i].version == 0) throw Error("migration '" + files[i].path.string() + "': versions start at 0001");
    if (i > 0 && files[i].version == files[i - 1].version) {
      throw Error("migration '" + files[i].path.string() + "': version " + std::to_string(files[i].version) +
                  " is also used by '" + files[i - 1].name + "'");
    }
  }
  return files;
}

int schema_version(Database& db) {
  ensure_version_table(db);
  Statement q(db, "SELECT COALESCE(MAX(version), 0) FROM schema_version");
  return q.step() ? static_cast<int>(q.column_int(0)) : 0;
}

MigrationResult apply_migrations(Database& db, const std::filesystem::path& folder) {
  const auto files = list_migrations(folder);
  MigrationResult result;
  result.schema_version = schema_version(db);
  const int newest_known = files.empty() ? 0 : files.back().version;
  if (result.schema_version > newest_known) {
    throw Error("database '" + db.path() + "' has schema version " + std::to_string(result.schema_version) +
                ", newer than the newest migration in '" + folder.string() + "' (" + std::to_string(newest_known) +
                "): this server is older than the database");
  }
  // What was applied must still be what the folder holds: a renamed or
  // removed file means this server and the database disagree on the schema.
  Statement applied(db, "SELECT version, name FROM schema_version ORDER BY version");
  while (applied.step()) {
    const int version = static_cast<int>(applied.column_int(0));
    const std::string name = applied.column_text(1);
    const auto match = std::find_if(files.begin(), files.end(), [&](const auto& f) { return f.version == version; });
    if (match == files.end() || match->name != name) {
      throw Error("database '" + db.path() + "' has migration '" + name + "' applied, but '" + folder.string() +
                  "' has " + (match == files.end() ? "no file of version " + std::to_string(version) : "'" + match->name + "'"));
    }
  }
  // A migration may rebuild a table others refer to (SQLite's way to change
  // a constraint): foreign keys are off while it runs, and every reference
  // is checked before it commits. (The pragma cannot change inside a transaction.)
  db.exec("PRAGMA foreign_keys=OFF", "migrations");
  try {
    for (const auto& file : files) {
      if (file.version <= result.schema_version) continue;
      const std::string sql = read_file(file.path);
      Transaction tx(db);
      db.exec(sql, "migration '" + file.path.string() + "' failed");
      Statement dangling(db, "PRAGMA foreign_key_check");
      if (dangling.step()) {
        throw Error("migration '" + file.path.string() + "' leaves a row of '" + dangling.column_text(0) +
                    "' referring to a missing row of '" + dangling.column_text(2) + "'");
      }
      Statement record(db, "INSERT INTO schema_version(version, name) VALUES (?, ?)");
      record.bind(1, static_cast<std::int64_t>(file.version)).bind(2, file.name).run();
      tx.commit();
      result.schema_version = file.version;
      result.applied.push_back(file.name);
    }
  } catch (...) {
    db.exec("PRAGMA foreign_keys=ON", "migrations");
    throw;
  }
  db.exec("PRAGMA foreign_keys=ON", "migrations");
  return result;
}

}  // namespace leadtime::storage
