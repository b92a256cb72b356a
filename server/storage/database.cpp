#include "server/storage/database.hpp"

#include "shared/core/error.hpp"

namespace leadtime::storage {

Database::Database(const std::string& path, Threading threading) : path_(path) {
  if (path != ":memory:") {
    const auto parent = std::filesystem::path(path).parent_path();
    std::error_code ec;
    if (!parent.empty()) std::filesystem::create_directories(parent, ec);
    if (ec) throw Error("database '" + path + "': cannot create folder '" + parent.string() + "': " + ec.message());
  }
  const int mutex = threading == Threading::serialized ? SQLITE_OPEN_FULLMUTEX : SQLITE_OPEN_NOMUTEX;
  const int rc = sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | mutex, nullptr);
  if (rc != SQLITE_OK) {
    const std::string msg = db_ != nullptr ? sqlite3_errmsg(db_) : sqlite3_errstr(rc);
    sqlite3_close(db_);
    db_ = nullptr;
    throw Error("database '" + path + "': cannot open: " + msg);
  }
  sqlite3_busy_timeout(db_, 5000);
  exec("PRAGMA journal_mode=WAL; PRAGMA synchronous=NORMAL; PRAGMA foreign_keys=ON;",
       "database '" + path + "': setting pragmas");
}

Database::~Database() { sqlite3_close(db_); }

void Database::exec(std::string_view sql, std::string_view context) {
  char* message = nullptr;
  const std::string text(sql);
  if (sqlite3_exec(db_, text.c_str(), nullptr, nullptr, &message) != SQLITE_OK) {
    const std::string what = message != nullptr ? message : sqlite3_errmsg(db_);
    sqlite3_free(message);
    throw Error(std::string(context) + ": " + what);
  }
}

std::int64_t Database::last_insert_rowid() const noexcept { return sqlite3_last_insert_rowid(db_); }

Statement::Statement(Database& db, std::string_view sql) : db_(db) {
  if (sqlite3_prepare_v2(db.handle(), sql.data(), static_cast<int>(sql.size()), &stmt_, nullptr) != SQLITE_OK) {
    throw Error("preparing '" + std::string(sql) + "': " + sqlite3_errmsg(db.handle()));
  }
}

Statement::~Statement() { sqlite3_finalize(stmt_); }

Statement& Statement::bind(int index, std::int64_t value) {
  sqlite3_bind_int64(stmt_, index, value);
  return *this;
}

Statement& Statement::bind(int index, double value) {
  sqlite3_bind_double(stmt_, index, value);
  return *this;
}

Statement& Statement::bind(int index, std::string_view value) {
  sqlite3_bind_text(stmt_, index, value.data(), static_cast<int>(value.size()), SQLITE_TRANSIENT);
  return *this;
}

Statement& Statement::bind_null(int index) {
  sqlite3_bind_null(stmt_, index);
  return *this;
}

bool Statement::step() {
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  const std::string what = sqlite3_errmsg(db_.handle());
  sqlite3_reset(stmt_);
  throw Error("database '" + db_.path() + "': " + what);
}

void Statement::run() {
  while (step()) {
  }
  reset();
}

void Statement::reset() noexcept {
  sqlite3_reset(stmt_);
  sqlite3_clear_bindings(stmt_);
}

std::int64_t Statement::column_int(int index) const noexcept { return sqlite3_column_int64(stmt_, index); }
double Statement::column_double(int index) const noexcept { return sqlite3_column_double(stmt_, index); }
bool Statement::column_is_null(int index) const noexcept { return sqlite3_column_type(stmt_, index) == SQLITE_NULL; }

int Statement::column_count() const noexcept { return sqlite3_column_count(stmt_); }
int Statement::column_type(int index) const noexcept { return sqlite3_column_type(stmt_, index); }

std::string_view Statement::column_name(int index) const noexcept {
  const char* name = sqlite3_column_name(stmt_, index);
  return name != nullptr ? std::string_view(name) : std::string_view();
}

std::string_view Statement::column_view(int index) const noexcept {
  const auto* text = reinterpret_cast<const char*>(sqlite3_column_text(stmt_, index));
  // Length after the text conversion, as SQLite documents.
  return text != nullptr ? std::string_view(text, static_cast<std::size_t>(sqlite3_column_bytes(stmt_, index)))
                         : std::string_view();
}

std::string Statement::column_text(int index) const {
  const auto* text = sqlite3_column_text(stmt_, index);
  return text != nullptr ? std::string(reinterpret_cast<const char*>(text)) : std::string();
}

Transaction::Transaction(Database& db) : db_(db) { db_.exec("BEGIN IMMEDIATE", "beginning a transaction"); }

Transaction::~Transaction() {
  if (!done_) sqlite3_exec(db_.handle(), "ROLLBACK", nullptr, nullptr, nullptr);
}

void Transaction::commit() {
  db_.exec("COMMIT", "committing a transaction");
  done_ = true;
}

}  // namespace leadtime::storage
