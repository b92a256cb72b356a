#pragma once

// Writes a session's provenance row (migrations/0007_provenance.sql), the
// first one when the session is made and each later state over it; one
// statement, prepared once per connection.

#include "server/storage/database.hpp"
#include "server/storage/recorder.hpp"

namespace leadtime::storage {

class ProvenanceWriter {
 public:
  explicit ProvenanceWriter(Database& db);
  // Inserts the row or replaces the one there; throws leadtime::Error.
  void write(const ProvenanceRecord& r);
  void reset() noexcept { upsert_.reset(); }

 private:
  Statement upsert_;
};

}  // namespace leadtime::storage
