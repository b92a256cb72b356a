#pragma once

// Writes a session's provenance row (migrations/0007_provenance.sql), the
// first one when the session is made and each later state over it; one
// statement, made from the table's descriptor (stream_catalog_tables.hpp)
// and prepared once per connection.

#include "server/storage/database.hpp"
#include "server/storage/record_columns.hpp"
#include "server/storage/records.hpp"
#include "server/storage/stream_catalog_tables.hpp"

namespace leadtime::storage {

class ProvenanceWriter {
 public:
  explicit ProvenanceWriter(Database& db) : upsert_(db, catalog::session_provenance) {}
  // Inserts the row or replaces the one there; throws leadtime::Error.
  void write(const ProvenanceRecord& r) { upsert_.write(r); }

 private:
  RecordStatement<catalog::session_provenance_columns> upsert_;
};

}  // namespace leadtime::storage
