#pragma once

// The export of a recorded experiment (docs/export.md): a study, one study
// session or one trial, as one zip of tidy tables — one file per stream
// table, the trials with their outcome's fields as columns, the subjects'
// pseudonymous fields (never subject_identities), studies, study sessions,
// blocks, notes, the teleoperation sessions (and session_provenance when
// the database has it), the data dictionary and a manifest.
//
// Streamed: every table is read with a prepared statement inside one read
// snapshot and written out as its rows come, so memory stays bounded
// whatever the size. A trial takes the rows of its teleoperation session in
// the trial's time range (server clock); a study or study session takes the
// whole teleoperation sessions it ran in.

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "server/export/row_format.hpp"
#include "server/export/zip_writer.hpp"
#include "server/storage/database.hpp"

namespace leadtime::server::exports {

enum class Scope : std::uint8_t { study, study_session, trial };

[[nodiscard]] std::string_view scope_name(Scope s) noexcept;  // "study", "study_session", "trial"
[[nodiscard]] std::optional<Scope> parse_scope(std::string_view text) noexcept;
[[nodiscard]] std::optional<Format> parse_format(std::string_view text) noexcept;

struct ExportRequest {
  Scope scope = Scope::study;
  std::int64_t id = 0;
  Format format = Format::csv;
};

// Shared between the export's thread and whoever reports on it.
struct ExportProgress {
  std::atomic<std::uint64_t> rows_done{0};
  std::atomic<std::uint64_t> rows_total{0};  // counted before the first row is written
  std::atomic<std::uint64_t> bytes{0};       // compressed bytes written so far
  std::atomic<bool> cancel{false};           // asks the export to stop (it then throws)
};

struct ExportSummary {
  std::uint64_t rows = 0;
  std::vector<std::pair<std::string, std::uint64_t>> files;  // name in the zip, rows
};

// Whether the study, study session or trial exists.
[[nodiscard]] bool scope_exists(storage::Database& db, Scope scope, std::int64_t id);

// Writes the export to `zip_path` from its own connection to the database
// at `db_path`. Throws leadtime::Error naming what failed (or that it was
// cancelled); the caller removes a partial file.
ExportSummary write_export(const std::string& db_path, const ExportRequest& request,
                           const std::filesystem::path& zip_path, ExportProgress& progress, ZipOptions options = {});

}  // namespace leadtime::server::exports
