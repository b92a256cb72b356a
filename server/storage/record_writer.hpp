#pragma once

// The recorder's prepared statements, one per recorded table, each made from
// the table's descriptor (stream_catalog_tables.hpp) and reused for every record.

#include <memory>

#include "server/storage/database.hpp"
#include "server/storage/records.hpp"

namespace leadtime::storage {

class RecordWriter {
 public:
  // Prepares every statement on `db`; throws leadtime::Error if one does not.
  explicit RecordWriter(Database& db);
  ~RecordWriter();

  // One row of the record's table; throws leadtime::Error with SQLite's message.
  void write(const Record& r);
  // After a failed batch: every statement of the connection reset, its
  // values cleared, so none holds the transaction open.
  void reset() noexcept;

 private:
  struct Statements;
  Database& db_;
  std::unique_ptr<Statements> statements_;
};

}  // namespace leadtime::storage
