#include "server/storage/migrations.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "shared/core/error.hpp"

namespace leadtime::storage {
namespace {

namespace fs = std::filesystem;

class TempFolder {
 public:
  TempFolder() {
    path_ = fs::temp_directory_path() /
            ("leadtime-mig-" + std::to_string(::getpid()) + "-" + std::to_string(counter_++));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempFolder() { fs::remove_all(path_); }
  void write(const std::string& name, const std::string& text) const { std::ofstream(path_ / name) << text; }
  [[nodiscard]] const fs::path& path() const { return path_; }

 private:
  static inline int counter_ = 0;
  fs::path path_;
};

int count_rows(Database& db, const std::string& table) {
  Statement q(db, "SELECT COUNT(*) FROM " + table);
  return q.step() ? static_cast<int>(q.column_int(0)) : -1;
}

bool table_exists(Database& db, const std::string& table) {
  Statement q(db, "SELECT COUNT(*) FROM sqlite_master WHERE type = 'table' AND name = ?");
  q.bind(1, table);
  return q.step() && q.column_int(0) == 1;
}

TEST(Migrations, ShippedMigrationsApplyToAFreshDatabase) {
  Database db(":memory:");
  const auto result = apply_migrations(db, LEADTIME_MIGRATIONS_DIR);
  EXPECT_GE(result.schema_version, 1);
  EXPECT_EQ(result.applied.size(), list_migrations(LEADTIME_MIGRATIONS_DIR).size());
  for (const char* table : {"sessions", "commands", "odometry", "operator_inputs", "events", "localizations",
                            "ground_truth", "time_exchanges"}) {
    EXPECT_TRUE(table_exists(db, table)) << table;
  }
}

TEST(Migrations, ReRunningIsANoOp) {
  TempFolder dir;
  const auto db_path = (dir.path() / "t.db").string();
  int first_version = 0;
  {
    Database db(db_path);
    first_version = apply_migrations(db, LEADTIME_MIGRATIONS_DIR).schema_version;
  }
  Database db(db_path);
  const auto again = apply_migrations(db, LEADTIME_MIGRATIONS_DIR);
  EXPECT_TRUE(again.applied.empty());
  EXPECT_EQ(again.schema_version, first_version);
  EXPECT_EQ(count_rows(db, "schema_version"), first_version);
}

TEST(Migrations, AppliesOnlyTheMissingOnesInOrder) {
  TempFolder dir;
  dir.write("0001_a.sql", "CREATE TABLE a (x INTEGER);");
  Database db(":memory:");
  EXPECT_EQ(apply_migrations(db, dir.path()).applied, std::vector<std::string>{"0001_a.sql"});
  dir.write("0003_c.sql", "CREATE TABLE c (z INTEGER REFERENCES b(y));");
  dir.write("0002_b.sql", "CREATE TABLE b (y INTEGER PRIMARY KEY);");
  const auto r = apply_migrations(db, dir.path());
  EXPECT_EQ(r.applied, (std::vector<std::string>{"0002_b.sql", "0003_c.sql"}));
  EXPECT_EQ(r.schema_version, 3);
}

TEST(Migrations, AFailingFileRollsBackAndIsNamed) {
  TempFolder dir;
  dir.write("0001_good.sql", "CREATE TABLE good (x INTEGER);");
  // The first statement succeeds, the second fails: both must be undone.
  dir.write("0002_broken.sql", "CREATE TABLE half (x INTEGER); INSERT INTO nowhere VALUES (1);");
  Database db(":memory:");
  try {
    (void)apply_migrations(db, dir.path());
    FAIL() << "a broken migration was accepted";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("0002_broken.sql"), std::string::npos) << what;
    EXPECT_NE(what.find("nowhere"), std::string::npos) << what;
  }
  EXPECT_TRUE(table_exists(db, "good"));
  EXPECT_FALSE(table_exists(db, "half"));
  EXPECT_EQ(schema_version(db), 1);
}

TEST(Migrations, BadFileNamesAndDuplicateVersionsAreRefused) {
  TempFolder dir;
  dir.write("0001_a.sql", "SELECT 1;");
  dir.write("1_b.sql", "SELECT 1;");
  EXPECT_THROW((void)list_migrations(dir.path()), Error);
  TempFolder dup;
  dup.write("0001_a.sql", "SELECT 1;");
  dup.write("0001_b.sql", "SELECT 1;");
  try {
    (void)list_migrations(dup.path());
    FAIL() << "duplicate version accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("0001_"), std::string::npos);
  }
  EXPECT_THROW((void)list_migrations(dir.path() / "missing"), Error);
}

TEST(Migrations, ARenamedAppliedFileIsRefused) {
  TempFolder dir;
  dir.write("0001_a.sql", "SELECT 1;");
  Database db(":memory:");
  (void)apply_migrations(db, dir.path());
  fs::rename(dir.path() / "0001_a.sql", dir.path() / "0001_renamed.sql");
  try {
    (void)apply_migrations(db, dir.path());
    FAIL() << "a renamed migration went unnoticed";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("0001_renamed.sql"), std::string::npos) << e.what();
  }
}

TEST(Migrations, ADatabaseNewerThanTheServerIsRefused) {
  TempFolder dir;
  dir.write("0001_a.sql", "SELECT 1;");
  dir.write("0002_b.sql", "SELECT 1;");
  Database db(":memory:");
  (void)apply_migrations(db, dir.path());
  fs::remove(dir.path() / "0002_b.sql");
  EXPECT_THROW((void)apply_migrations(db, dir.path()), Error);
}

}  // namespace
}  // namespace leadtime::storage

namespace leadtime::storage {
namespace {

// The shipped migrations up to `version`, copied into a folder of their own.
void copy_migrations_up_to(const fs::path& to, int version) {
  for (const auto& f : list_migrations(LEADTIME_MIGRATIONS_DIR)) {
    if (f.version <= version) fs::copy_file(f.path, to / f.name, fs::copy_options::skip_existing);
  }
}

TEST(Migrations, TheExperimentsMigrationRebuildsSessionsKeepingEveryRowAndReference) {
  TempFolder dir;
  copy_migrations_up_to(dir.path(), 3);
  Database db(":memory:");
  ASSERT_EQ(apply_migrations(db, dir.path()).schema_version, 3);
  db.exec("INSERT INTO sessions(id, name, kind, agent, status, virtual_delay_ms) VALUES (5, 's', 'driving', 'a', 'ended', 100);"
          "INSERT INTO events(session_id, at_ns, kind) VALUES (5, 1, 'session_started');"
          "INSERT INTO commands(session_id, seq, issued_at_ns, exec_at_ns, speed_mps, curvature_per_m) VALUES (5, 1, 1, 2, 0.5, 0);");
  EXPECT_THROW(db.exec("INSERT INTO sessions(name, kind, agent, status, virtual_delay_ms) VALUES ('c', 'catching', 'a', 'active', 100)"),
               Error);
  copy_migrations_up_to(dir.path(), 4);
  const auto r = apply_migrations(db, dir.path());
  EXPECT_EQ(r.applied, std::vector<std::string>{"0004_experiments.sql"});
  EXPECT_EQ(count_rows(db, "sessions"), 1);
  EXPECT_EQ(count_rows(db, "events"), 1);
  EXPECT_EQ(count_rows(db, "commands"), 1);
  // Catching sessions now; the references still hold and are enforced again.
  db.exec("INSERT INTO sessions(name, kind, agent, status, virtual_delay_ms) VALUES ('c', 'catching', 'a', 'active', 100)");
  EXPECT_THROW(db.exec("INSERT INTO events(session_id, at_ns, kind) VALUES (999, 1, 'x')"), Error);
  Statement check(db, "PRAGMA integrity_check");
  ASSERT_TRUE(check.step());
  EXPECT_EQ(check.column_text(0), "ok");
  Statement fk(db, "PRAGMA foreign_key_check");
  EXPECT_FALSE(fk.step());
  EXPECT_TRUE(table_exists(db, "subject_identities"));
}

TEST(Migrations, AMigrationLeavingADanglingReferenceIsRefused) {
  TempFolder dir;
  dir.write("0001_a.sql", "CREATE TABLE p (id INTEGER PRIMARY KEY); CREATE TABLE c (p INTEGER REFERENCES p(id));");
  dir.write("0002_b.sql", "INSERT INTO c VALUES (42);");
  Database db(":memory:");
  try {
    (void)apply_migrations(db, dir.path());
    FAIL() << "accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("0002_b.sql' leaves a row of 'c' referring to a missing row of 'p'"),
              std::string::npos)
        << e.what();
  }
  EXPECT_EQ(schema_version(db), 1);
  EXPECT_THROW(db.exec("INSERT INTO c VALUES (43)"), Error);  // foreign keys are on again
}

}  // namespace
}  // namespace leadtime::storage
