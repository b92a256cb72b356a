#include "server/storage/migrations.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <utility>
#include <vector>

#include "server/experiments/study_states.hpp"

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
  // One row per migration file (versions may skip a number: each file keeps the one it was given).
  std::int64_t files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(LEADTIME_MIGRATIONS_DIR)) {
    files += entry.path().extension() == ".sql" ? 1 : 0;
  }
  EXPECT_EQ(count_rows(db, "schema_version"), files);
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

namespace leadtime::storage {
namespace {

// Every row of `table` in id order, each as its columns' SQL literals.
std::vector<std::string> table_rows(Database& db, const std::string& table) {
  std::vector<std::string> out;
  Statement q(db, "SELECT * FROM " + table + " ORDER BY id");
  while (q.step()) {
    std::string row;
    for (int i = 0; i < q.column_count(); ++i) {
      row += (i ? "|" : "") + std::string(q.column_name(i)) + "=" + (q.column_is_null(i) ? "NULL" : q.column_text(i));
    }
    out.push_back(row);
  }
  return out;
}

std::string one_text(Database& db, const std::string& sql) {
  Statement q(db, sql);
  return q.step() && !q.column_is_null(0) ? q.column_text(0) : "";
}

// A study with a session and a trial in every state, each row as the
// server writes it; ids 1–6 of study_sessions and trials, 49 the highest
// id ever given (that row deleted).
void fill_every_state(Database& db) {
  db.exec(R"sql(
    INSERT INTO sessions(id, name, kind, agent, status, virtual_delay_ms) VALUES (1, 'live', 'catching', 'a', 'ended', 100);
    INSERT INTO studies(id, name, protocol_name, protocol_json, seed) VALUES (1, 's', 'p', '{}', 7);
    INSERT INTO subjects(id, study_id, code) VALUES (1, 1, 'S1'), (2, 1, 'S2'), (3, 1, 'S3'), (4, 1, 'S4'), (5, 1, 'S5'), (6, 1, 'S6');
    INSERT INTO study_sessions(id, study_id, subject_id, state, square_row, condition_order, seed, session_id, started_at, ended_at) VALUES
      (1, 1, 1, 'scheduled', 0, '["A"]', 1, NULL, NULL, NULL),
      (2, 1, 2, 'running', 1, '["A"]', 2, 1, '2026-01-01T10:00:00.000Z', NULL),
      (3, 1, 3, 'paused', 0, '["A"]', 3, 1, '2026-01-01T10:00:00.000Z', NULL),
      (4, 1, 4, 'completed', 1, '["A"]', 4, 1, '2026-01-01T10:00:00.000Z', '2026-01-01T11:00:00.000Z'),
      (5, 1, 5, 'aborted', 0, '["A"]', 5, 1, '2026-01-01T10:00:00.000Z', '2026-01-01T11:00:00.000Z'),
      (6, 1, 6, 'cancelled', 1, '["A"]', 6, NULL, NULL, '2026-01-01T11:00:00.000Z'),
      (49, 1, 6, 'cancelled', 1, '["A"]', 6, NULL, NULL, '2026-01-01T11:00:00.000Z');
    DELETE FROM study_sessions WHERE id = 49;
    INSERT INTO blocks(id, study_session_id, position, kind, condition, system, interface) VALUES (1, 2, 0, 'condition', 'A', 'A', 'display');
    INSERT INTO trials(id, block_id, number, set_number, recorded, state, redo_of, started_at_ns, ended_at_ns, outcome, session_id) VALUES
      (1, 1, 1, 0, 0, 'completed', NULL, 1000, 2000, '{"caught":true}', 1),
      (2, 1, 2, 1, 1, 'redone', NULL, 3000, 4000, '{"caught":false}', 1),
      (3, 1, 2, 1, 1, 'aborted', 2, 5000, NULL, NULL, 1),
      (4, 1, 2, 1, 1, 'running', 3, 6000, NULL, NULL, 1),
      (5, 1, 3, 1, 1, 'pending', NULL, NULL, NULL, NULL, NULL),
      (6, 1, 4, 1, 1, 'aborted', NULL, 7000, 8000, '{"aborted":"no throw outcome in time"}', 1),
      (49, 1, 5, 1, 1, 'pending', NULL, NULL, NULL, NULL, NULL);
    DELETE FROM trials WHERE id = 49;
    INSERT INTO notes(study_session_id, trial_id, text) VALUES (2, 3, 'on trial 3'), (2, NULL, 'session note');
  )sql");
}

TEST(Migrations, TheStateChecksMigrationKeepsEveryRowIdIndexAndReference) {
  TempFolder dir;
  copy_migrations_up_to(dir.path(), 9);
  Database db(":memory:");
  ASSERT_EQ(apply_migrations(db, dir.path()).schema_version, 9);
  fill_every_state(db);
  std::map<std::string, std::vector<std::string>> before;
  for (const char* table : {"study_sessions", "trials", "blocks", "notes"}) before[table] = table_rows(db, table);
  const std::string columns_before = one_text(db, "SELECT group_concat(name, ',') FROM pragma_table_info('trials')") +
                                     ";" +
                                     one_text(db, "SELECT group_concat(name, ',') FROM pragma_table_info('study_sessions')");
  ASSERT_EQ(before["trials"].size(), 6u);
  ASSERT_EQ(before["study_sessions"].size(), 6u);

  copy_migrations_up_to(dir.path(), 10);
  EXPECT_EQ(apply_migrations(db, dir.path()).applied, std::vector<std::string>{"0010_state_checks.sql"});
  for (const auto& [table, rows] : before) EXPECT_EQ(table_rows(db, table), rows) << table;
  EXPECT_EQ(one_text(db, "SELECT group_concat(name, ',') FROM pragma_table_info('trials')") + ";" +
                one_text(db, "SELECT group_concat(name, ',') FROM pragma_table_info('study_sessions')"),
            columns_before);
  // The new CHECKs are there, the old tables' names gone, the indexes back.
  EXPECT_NE(one_text(db, "SELECT sql FROM sqlite_master WHERE name = 'trials'").find("trial_started_as_its_state_says"),
            std::string::npos);
  EXPECT_EQ(count_rows(db, "sqlite_master WHERE name LIKE '%rebuilt%'"), 0);
  EXPECT_EQ(one_text(db, "SELECT sql FROM sqlite_master WHERE name = 'trials_by_block'"),
            "CREATE INDEX trials_by_block ON trials(block_id, number)");
  EXPECT_EQ(one_text(db, "SELECT sql FROM sqlite_master WHERE name = 'study_sessions_by_study'"),
            "CREATE INDEX study_sessions_by_study ON study_sessions(study_id, state)");
  // Ids are never given twice: the sequences go on after 49.
  EXPECT_EQ(one_text(db, "SELECT seq FROM sqlite_sequence WHERE name = 'trials'"), "49");
  EXPECT_EQ(one_text(db, "SELECT seq FROM sqlite_sequence WHERE name = 'study_sessions'"), "49");
  EXPECT_EQ(count_rows(db, "sqlite_sequence WHERE name = 'trials'"), 1);
  db.exec("INSERT INTO trials(block_id, number, set_number, recorded) VALUES (1, 9, 1, 1)");
  EXPECT_EQ(db.last_insert_rowid(), 50);
  // References to and from the rebuilt tables hold and are enforced again.
  Statement fk(db, "PRAGMA foreign_key_check");
  EXPECT_FALSE(fk.step());
  EXPECT_THROW(db.exec("INSERT INTO trials(block_id, number, set_number, recorded) VALUES (999, 1, 1, 1)"), Error);
  EXPECT_THROW(db.exec("INSERT INTO notes(study_session_id, text) VALUES (999, 'x')"), Error);
  EXPECT_THROW(db.exec("INSERT INTO trials(block_id, number, set_number, recorded, redo_of) VALUES (1, 9, 1, 1, 999)"),
               Error);
  EXPECT_THROW(db.exec("INSERT INTO blocks(study_session_id, position, kind, condition, system, interface) "
                       "VALUES (999, 0, 'condition', 'A', 'A', 'display')"),
               Error);
  EXPECT_EQ(one_text(db, "PRAGMA integrity_check"), "ok");
}

TEST(Migrations, ARowItsStateContradictsIsRefusedByTheDatabase) {
  Database db(":memory:");
  (void)apply_migrations(db, LEADTIME_MIGRATIONS_DIR);
  fill_every_state(db);
  const std::vector<std::pair<std::string, std::string>> refused = {
      {"UPDATE study_sessions SET state = 'finished' WHERE id = 1", "CHECK constraint failed"},
      {"UPDATE study_sessions SET state = 'running' WHERE id = 1", "study_session_started_as_its_state_says"},
      {"UPDATE study_sessions SET state = 'completed' WHERE id = 3", "study_session_ended_as_its_state_says"},
      {"UPDATE study_sessions SET state = 'cancelled' WHERE id = 3", "study_session_started_as_its_state_says"},
      {"UPDATE study_sessions SET state = 'scheduled' WHERE id = 6", "study_session_ended_as_its_state_says"},
      {"UPDATE study_sessions SET ended_at = '2026-01-01T12:00:00.000Z' WHERE id = 2",
       "study_session_ended_as_its_state_says"},
      {"UPDATE trials SET state = 'done' WHERE id = 1", "CHECK constraint failed"},
      {"UPDATE trials SET state = 'running' WHERE id = 5", "trial_started_as_its_state_says"},
      {"UPDATE trials SET state = 'completed' WHERE id = 4", "trial_ended_as_its_state_says"},
      {"UPDATE trials SET state = 'pending' WHERE id = 3", "trial_started_as_its_state_says"},
      {"UPDATE trials SET outcome = '{}' WHERE id = 5", "trial_ended_as_its_state_says"},
      {"UPDATE trials SET ended_at_ns = 9000 WHERE id = 4", "trial_ended_as_its_state_says"},
      {"INSERT INTO trials(block_id, number, set_number, recorded, state) VALUES (1, 9, 1, 1, 'aborted')",
       "trial_started_as_its_state_says"},
  };
  const std::vector<std::string> kept = table_rows(db, "trials");
  for (const auto& [sql, constraint] : refused) {
    try {
      db.exec(sql);
      ADD_FAILURE() << "accepted: " << sql;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(constraint), std::string::npos) << sql << " -> " << e.what();
    }
  }
  EXPECT_EQ(table_rows(db, "trials"), kept);
  // The moves the server makes are accepted: a go, an end, an abort, a start, an end of a session.
  db.exec("UPDATE trials SET state = 'running', started_at_ns = 9000, session_id = 1 WHERE id = 5;"
          "UPDATE trials SET state = 'completed', ended_at_ns = 9500, outcome = '{\"caught\":true}' WHERE id = 5;"
          "UPDATE trials SET state = 'aborted' WHERE id = 4;"
          "UPDATE study_sessions SET state = 'running', started_at = '2026-01-02T10:00:00.000Z' WHERE id = 1;"
          "UPDATE study_sessions SET state = 'completed', ended_at = '2026-01-02T11:00:00.000Z' WHERE id = 1;");
  EXPECT_EQ(count_rows(db, "trials WHERE state = 'completed'"), 2);
}

// The state columns' CHECK lists name exactly the states of the tables in
// server/experiments/study_states.hpp, in their order.
template <typename State>
void expect_state_list(Database& db, const std::string& table) {
  const std::string sql = one_text(db, "SELECT sql FROM sqlite_master WHERE type = 'table' AND name = '" + table + "'");
  const auto at = sql.find("CHECK (state IN (");
  ASSERT_NE(at, std::string::npos) << sql;
  const auto from = at + std::string("CHECK (state IN (").size();
  const std::string listed = sql.substr(from, sql.find(')', from) - from);
  std::string expected;
  for (const State s : server::experiments::all_values<State>()) {
    expected += (expected.empty() ? "'" : ", '") + std::string(server::experiments::name_of(s)) + "'";
  }
  EXPECT_EQ(listed, expected) << table;
}

TEST(Migrations, TheStateColumnsHoldExactlyTheStatesOfTheTransitionTables) {
  Database db(":memory:");
  (void)apply_migrations(db, LEADTIME_MIGRATIONS_DIR);
  expect_state_list<server::experiments::StudySessionState>(db, "study_sessions");
  expect_state_list<server::experiments::TrialState>(db, "trials");
}

TEST(Migrations, AState0009HeldThatContradictsItsRowStopsTheMigrationAndKeepsTheData) {
  TempFolder dir;
  copy_migrations_up_to(dir.path(), 9);
  Database db(":memory:");
  (void)apply_migrations(db, dir.path());
  fill_every_state(db);
  db.exec("UPDATE trials SET started_at_ns = NULL WHERE id = 4");  // running, yet never started
  copy_migrations_up_to(dir.path(), 10);
  try {
    (void)apply_migrations(db, dir.path());
    FAIL() << "migrated";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("0010_state_checks.sql"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("trial_started_as_its_state_says"), std::string::npos) << e.what();
  }
  EXPECT_EQ(schema_version(db), 9);
  EXPECT_EQ(count_rows(db, "trials"), 6);
  EXPECT_EQ(count_rows(db, "study_sessions"), 6);
  EXPECT_EQ(count_rows(db, "sqlite_master WHERE name LIKE '%rebuilt%'"), 0);
}

}  // namespace
}  // namespace leadtime::storage
