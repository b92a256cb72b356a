#pragma once

// A thin RAII layer over the SQLite C API: a connection, prepared statements
// that are reused, and a transaction that rolls back unless committed.

#include <sqlite3.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace leadtime::storage {

class Database {
 public:
  // serialized: any thread may use the connection (SQLite locks it on every
  // call). one_thread: only the thread that uses it, without those locks
  // (a reader streaming millions of values, as an export does).
  enum class Threading : std::uint8_t { serialized, one_thread };

  // Opens (creating if needed) the database at `path`, ":memory:" for a
  // private in-memory one. Turns on WAL, foreign keys and a busy timeout.
  // Throws leadtime::Error naming the path.
  explicit Database(const std::string& path, Threading threading = Threading::serialized);
  ~Database();
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;

  // Runs one or more statements; throws leadtime::Error with SQLite's message,
  // prefixed by `context`.
  void exec(std::string_view sql, std::string_view context = "sql");

  [[nodiscard]] sqlite3* handle() const noexcept { return db_; }
  [[nodiscard]] const std::string& path() const noexcept { return path_; }
  [[nodiscard]] std::int64_t last_insert_rowid() const noexcept;

 private:
  sqlite3* db_ = nullptr;
  std::string path_;
};

class Statement {
 public:
  Statement(Database& db, std::string_view sql);
  ~Statement();
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  Statement& bind(int index, std::int64_t value);
  Statement& bind(int index, double value);
  Statement& bind(int index, std::string_view value);
  Statement& bind_null(int index);

  // Advances to the next row; false when done. Throws on error.
  [[nodiscard]] bool step();
  // Runs a statement that returns no rows, then resets it for reuse.
  void run();
  void reset() noexcept;

  [[nodiscard]] std::int64_t column_int(int index) const noexcept;
  [[nodiscard]] double column_double(int index) const noexcept;
  [[nodiscard]] std::string column_text(int index) const;
  [[nodiscard]] bool column_is_null(int index) const noexcept;
  // For readers of any table (exports): how many columns a row has, their
  // names, each value's storage class (SQLITE_INTEGER, SQLITE_FLOAT,
  // SQLITE_TEXT, SQLITE_BLOB, SQLITE_NULL), and text without a copy (valid
  // until the next step).
  [[nodiscard]] int column_count() const noexcept;
  [[nodiscard]] std::string_view column_name(int index) const noexcept;
  [[nodiscard]] int column_type(int index) const noexcept;
  [[nodiscard]] std::string_view column_view(int index) const noexcept;

 private:
  Database& db_;
  sqlite3_stmt* stmt_ = nullptr;
};

// BEGIN IMMEDIATE on construction; ROLLBACK in the destructor unless commit()
// was called. The destructor never throws.
class Transaction {
 public:
  explicit Transaction(Database& db);
  ~Transaction();
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;

  void commit();

 private:
  Database& db_;
  bool done_ = false;
};

}  // namespace leadtime::storage
