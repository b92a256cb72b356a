#include "server/export/exporter.hpp"

#include <gtest/gtest.h>

#include <charconv>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "server/export/data_dictionary.hpp"
#include "server/export/export_jobs.hpp"
#include "server/storage/database.hpp"
#include "server/storage/migrations.hpp"
#include "tests/support/zip_reader.hpp"
#include "tests/support/temp_folder.hpp"

namespace leadtime::server::exports {
namespace {

namespace fs = std::filesystem;
using Rows = std::vector<std::vector<std::string>>;

// A study with two subjects (identities on file), one study session run in
// teleoperation session 1 with two trials, and a second session that
// belongs to no study. Haptic samples every 100 ns from 500 to 4500 in
// session 1, values chosen to need all 17 digits.
class ExporterTest : public ::testing::Test {
 protected:
  void SetUp() override {
    db_path_ = testing::migrated_database(dir_ / "test.db");
    storage::Database db(db_path_);
    db.exec(R"sql(
      INSERT INTO sessions(id, name, kind, agent, status, virtual_delay_ms) VALUES
        (1, 'catching 1', 'catching', '127.0.0.1:7100', 'ended', 100),
        (2, 'other', 'driving', '127.0.0.1:7100', 'ended', 250);
      INSERT INTO studies(id, name, protocol_name, protocol_json, seed) VALUES (1, 'Exp 1', 'experiment1', '{"name":"experiment1"}', 7);
      INSERT INTO subjects(id, study_id, code, age, sex, handedness) VALUES
        (1, 1, 'S01', 31, 'female', 'right'), (2, 1, 'S02', NULL, NULL, 'left');
      INSERT INTO subject_identities(subject_id, full_name, contact) VALUES
        (1, 'Ada Secretname', 'ada@private.example'), (2, 'Bob Hiddenname', 'bob@private.example');
      INSERT INTO subject_identity_changes(subject_id, changed_by, field, old_value, new_value) VALUES
        (1, 'experimenter', 'full_name', 'Ada Oldsecret', 'Ada Secretname');
      INSERT INTO study_sessions(id, study_id, subject_id, state, square_row, condition_order, seed, session_id,
                                 started_at, ended_at)
        VALUES (1, 1, 1, 'completed', 0, '["A","B"]', 7, 1, '2026-12-12T09:00:00.000Z', '2026-12-12T10:00:00.000Z');
      INSERT INTO blocks(id, study_session_id, position, kind, condition, system, interface) VALUES
        (1, 1, 0, 'condition', 'A', 'A', 'stereo');
      INSERT INTO trials(id, block_id, number, set_number, recorded, state, started_at_ns, ended_at_ns, outcome) VALUES
        (1, 1, 1, 1, 1, 'completed', 1000, 2000, '{"caught":true,"closest_m":0.0123,"throw_number":4}'),
        (2, 1, 2, 1, 1, 'aborted', 3000, 4000, '{"aborted":"no throw outcome in time","extra_key":2.5}');
      INSERT INTO notes(study_session_id, trial_id, text) VALUES (1, 1, 'wobbly, "then" fine'), (1, NULL, 'session note');
      INSERT INTO events(session_id, at_ns, kind, detail) VALUES
        (1, 1500, 'throw_requested', 'a, "quoted"
line'), (1, 3500, 'link_down', ''), (2, 1500, 'session_started', 'other');
      INSERT INTO ground_truth(session_id, measured_at_ns, x_m, y_m, heading_rad) VALUES (1, 1500, 1, 2, 3);
    )sql");
    storage::Statement h(db,
                         "INSERT INTO haptic_samples VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, "
                         "?, ?, ?, ?, ?, ?, ?, ?, ?)");
    for (int i = 0; i <= 40; ++i) {
      const std::int64_t at = 500 + 100 * i;
      h.bind(1, std::int64_t{1}).bind(2, at).bind(3, std::int64_t{i});
      for (int c = 4; c <= 28; ++c) {
        if (c == 10 || c == 11 || c == 12 || c == 24) {
          h.bind(c, std::int64_t{c == 10 ? 5 : (c == 24 ? 3 : i % 2)});
        } else if (c == 25) {
          h.bind(c, std::string_view(i % 3 == 0 ? "spin" : "arc"));
        } else {
          h.bind(c, value(i, c));
        }
      }
      h.run();
    }
    // The other session's samples must never be in session 1's exports.
    db.exec(
        "INSERT INTO haptic_samples SELECT 2, at_ns, device_seq, device_x_m, device_y_m, device_z_m, device_vx_mps, "
        "device_vy_mps, device_vz_mps, buttons, engaged, rotate_mode, handle_x_m, handle_y_m, handle_z_m, "
        "environment_fx_n, environment_fy_n, environment_fz_n, coupling_fx_n, coupling_fy_n, coupling_fz_n, "
        "obstacle_fx_n, obstacle_fy_n, collision_points, mode, speed_mps, curvature_per_m, turn_rate_radps "
        "FROM haptic_samples WHERE session_id = 1");
  }

  // A value of 17 significant digits, negative for even columns.
  static double value(int row, int column) {
    return (column % 2 == 0 ? -1.0 : 1.0) * (1.0 / 3.0 + row * 0.1 + column * 1e-9) * std::pow(10.0, column % 5 - 2);
  }

  fs::path run_export(Scope scope, std::int64_t id, Format format = Format::csv) {
    const fs::path zip =
        dir_ / (std::string(scope_name(scope)) + std::to_string(id) + std::string(format_name(format)) + ".zip");
    ExportProgress progress;
    (void)write_export(db_path_, ExportRequest{scope, id, format}, zip, progress);
    EXPECT_EQ(progress.rows_done.load(), progress.rows_total.load());
    return zip;
  }

  static Rows csv(test::ZipReader& zip, const std::string& name) { return parse_csv(zip.read(name)); }

  std::vector<std::string> table_columns(const std::string& table) {
    storage::Database db(db_path_);
    storage::Statement q(db, "SELECT name FROM pragma_table_info(?) ORDER BY cid");
    q.bind(1, std::string_view(table));
    std::vector<std::string> names;
    while (q.step()) names.push_back(q.column_text(0));
    return names;
  }

  testing::TempFolder dir_{"export"};
  std::string db_path_;
};

double parse_double(const std::string& s) {
  double v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  EXPECT_EQ(r.ptr, s.data() + s.size()) << s;
  return v;
}

std::size_t column_of(const Rows& rows, const std::string& name) {
  const auto& header = rows.at(0);
  const auto it = std::find(header.begin(), header.end(), name);
  EXPECT_NE(it, header.end()) << name;
  return static_cast<std::size_t>(it - header.begin());
}

TEST_F(ExporterTest, AStudySessionHoldsEveryRowOfItsSessionAndTheValuesRoundTrip) {
  const fs::path path = run_export(Scope::study_session, 1);
  test::ZipReader zip(path);
  const Rows rows = csv(zip, "haptic_samples.csv");
  EXPECT_EQ(rows.at(0), table_columns("haptic_samples"));
  ASSERT_EQ(rows.size(), 1u + 41u);  // header and every sample of session 1, none of session 2
  for (int i = 0; i <= 40; ++i) {
    const auto& r = rows[static_cast<std::size_t>(i) + 1];
    ASSERT_EQ(r.size(), 28u);
    EXPECT_EQ(r[0], "1");
    EXPECT_EQ(r[1], std::to_string(500 + 100 * i));
    EXPECT_EQ(r[24], i % 3 == 0 ? "spin" : "arc");
    for (int c = 4; c <= 28; ++c) {
      if (c == 10 || c == 11 || c == 12 || c == 24 || c == 25) continue;
      // Bit for bit the double that was stored.
      EXPECT_EQ(parse_double(r[static_cast<std::size_t>(c) - 1]), value(i, c)) << "row " << i << " column " << c;
    }
  }
  const Rows events = csv(zip, "events.csv");
  ASSERT_EQ(events.size(), 3u);
  EXPECT_EQ(events[1][3], "a, \"quoted\"\nline");
  EXPECT_EQ(csv(zip, "sessions.csv").size(), 2u);  // session 1 only
  const Rows trials = csv(zip, "trials.csv");
  ASSERT_EQ(trials.size(), 3u);
  EXPECT_EQ(trials[1][column_of(trials, "subject_code")], "S01");
  EXPECT_EQ(trials[1][column_of(trials, "outcome_caught")], "1");
  EXPECT_EQ(trials[1][column_of(trials, "outcome_closest_m")], "0.0123");
  EXPECT_EQ(trials[1][column_of(trials, "outcome_throw_number")], "4");
  EXPECT_EQ(trials[1][column_of(trials, "duration_s")], "1e-06");
  EXPECT_EQ(trials[2][column_of(trials, "outcome_aborted")], "no throw outcome in time");
  EXPECT_EQ(trials[2][column_of(trials, "outcome_extra_key")], "2.5");  // a key the dictionary does not know
  EXPECT_EQ(trials[1][column_of(trials, "outcome_aborted")], "");
  // The manifest counts what each file holds.
  const auto manifest = nlohmann::json::parse(zip.read("manifest.json"));
  EXPECT_EQ(manifest["scope"], "study_session");
  EXPECT_EQ(manifest["sessions"], nlohmann::json::array({1}));
  std::map<std::string, std::uint64_t> files;
  for (const auto& f : manifest["files"]) files[f["name"]] = f["rows"];
  EXPECT_EQ(files["haptic_samples.csv"], 41u);
  EXPECT_EQ(files["notes.csv"], 2u);
}

TEST_F(ExporterTest, ATrialHoldsOnlyTheRowsOfItsTimeRange) {
  const fs::path path = run_export(Scope::trial, 1);
  test::ZipReader zip(path);
  const Rows rows = csv(zip, "haptic_samples.csv");
  ASSERT_EQ(rows.size(), 1u + 11u);  // at_ns 1000, 1100, …, 2000
  EXPECT_EQ(rows[1][1], "1000");
  EXPECT_EQ(rows[11][1], "2000");
  const Rows events = csv(zip, "events.csv");
  ASSERT_EQ(events.size(), 2u);  // 1500 in, 3500 (the other trial's) out
  EXPECT_EQ(events[1][1], "1500");
  EXPECT_EQ(csv(zip, "ground_truth.csv").size(), 2u);  // agent clock, no sync exchanges: offset 0
  const Rows trials = csv(zip, "trials.csv");
  ASSERT_EQ(trials.size(), 2u);
  EXPECT_EQ(trials[1][0], "1");
  const Rows notes = csv(zip, "notes.csv");
  ASSERT_EQ(notes.size(), 2u);  // the trial's note only
  EXPECT_EQ(notes[1][column_of(notes, "text")], "wobbly, \"then\" fine");
  const auto manifest = nlohmann::json::parse(zip.read("manifest.json"));
  EXPECT_EQ(manifest["time_range_ns"]["from"], 1000);
  EXPECT_EQ(manifest["time_range_ns"]["to"], 2000);
}

TEST_F(ExporterTest, ATrialRangeOnTheAgentClockIsShiftedByTheMeasuredOffset) {
  {
    storage::Database db(db_path_);
    // The agent's clock 10 000 ns ahead (t2 - t1 = 10 050, t3 - t4 = 9 950).
    db.exec("INSERT INTO time_exchanges VALUES (1, 1000, 11050, 11060, 1110)");
    db.exec("INSERT INTO ground_truth(session_id, measured_at_ns, x_m, y_m, heading_rad) VALUES (1, 11500, 4, 5, 6)");
  }
  test::ZipReader zip(run_export(Scope::trial, 1));
  const Rows truth = csv(zip, "ground_truth.csv");
  ASSERT_EQ(truth.size(), 2u);
  EXPECT_EQ(truth[1][1], "11500");
}

TEST_F(ExporterTest, NoIdentityEverAppearsInAnyFile) {
  test::ZipReader zip(run_export(Scope::study, 1));
  const auto names = zip.names();
  EXPECT_EQ(std::count(names.begin(), names.end(), "subject_identities.csv"), 0);
  for (const auto& name : names) {
    const std::string text = zip.read(name);
    for (const char* secret : {"Secretname", "Hiddenname", "private.example", "Oldsecret"}) {
      EXPECT_EQ(text.find(secret), std::string::npos) << secret << " in " << name;
    }
  }
  const Rows subjects = csv(zip, "subjects.csv");
  ASSERT_EQ(subjects.size(), 3u);  // both subjects of the study
  EXPECT_EQ(subjects[0], table_columns("subjects"));
  EXPECT_EQ(subjects[1][column_of(subjects, "code")], "S01");
  EXPECT_EQ(subjects[2][column_of(subjects, "age")], "");  // NULL: empty
}

TEST_F(ExporterTest, TheDictionaryDescribesEveryColumnOfEveryExportedTable) {
  test::ZipReader zip(run_export(Scope::study, 1));
  std::set<std::string> exported;
  for (const auto& name : zip.names()) {
    if (name.ends_with(".csv") && name != "data_dictionary.csv") exported.insert(name.substr(0, name.size() - 4));
  }
  // Every table of the schema is exported, except the identities and their
  // history, the bookkeeping ones and the access tokens (hashes that admit nobody, but no data).
  storage::Database db(db_path_);
  storage::Statement tables(db, "SELECT name FROM sqlite_master WHERE type = 'table' AND name NOT LIKE 'sqlite_%'");
  const std::set<std::string> not_exported = {"subject_identities", "subject_identity_changes", "square_assignments",
                                              "schema_version", "observer_tokens"};
  while (tables.step()) {
    const std::string t = tables.column_text(0);
    if (not_exported.contains(t)) continue;
    EXPECT_TRUE(exported.contains(t)) << "table " << t << " is not exported";
  }
  std::size_t checked = 0;
  for (const auto& file : exported) {
    // A table's columns from the schema; the trials file's and the analyses' (a study's export) from their header.
    const bool from_header = file == "trials" || file.starts_with("analysis_");
    const auto columns = from_header ? csv(zip, file + ".csv").at(0) : table_columns(file);
    ASSERT_FALSE(columns.empty()) << file;
    EXPECT_EQ(csv(zip, file + ".csv").at(0), columns) << file;
    for (const auto& column : columns) {
      if (file == "trials" && column == "outcome_extra_key") continue;  // an outcome key of this test's own
      const DictionaryEntry* e = find_dictionary_entry(file, column);
      EXPECT_NE(e, nullptr) << file << "." << column << " has no entry in docs/data_dictionary.csv";
      if (e != nullptr) {
        EXPECT_FALSE(e->meaning.empty()) << file << "." << column;
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 200u);
  // Nothing in the dictionary names a column that is not there.
  for (const auto& e : data_dictionary()) {
    const bool from_header = e.file == "trials" || e.file.starts_with("analysis_");
    const auto columns = from_header ? csv(zip, e.file + ".csv").at(0) : table_columns(e.file);
    EXPECT_NE(std::find(columns.begin(), columns.end(), e.column), columns.end()) << e.file << "." << e.column;
  }
  // The zip's copy: one row per exported column, the unknown outcome key marked.
  const Rows dictionary = csv(zip, "data_dictionary.csv");
  EXPECT_EQ(dictionary.at(0), (std::vector<std::string>{"file", "column", "type", "unit", "clock", "meaning"}));
  std::size_t undescribed = 0;
  for (const auto& row : dictionary) undescribed += row.at(5).starts_with("not described") ? 1 : 0;
  EXPECT_EQ(undescribed, 1u);
}

TEST_F(ExporterTest, JsonLinesHoldTheSameValuesAsTypedJson) {
  test::ZipReader zip(run_export(Scope::study_session, 1, Format::jsonl));
  const std::string text = zip.read("haptic_samples.jsonl");
  std::vector<nlohmann::json> lines;
  std::size_t at = 0;
  while (at < text.size()) {
    const auto end = text.find('\n', at);
    lines.push_back(nlohmann::json::parse(text.substr(at, end - at)));
    at = end + 1;
  }
  ASSERT_EQ(lines.size(), 41u);
  EXPECT_EQ(lines[3]["at_ns"], 800);
  EXPECT_EQ(lines[3]["device_x_m"].get<double>(), value(3, 4));
  EXPECT_EQ(lines[3]["mode"], "spin");
  const std::string trials = zip.read("trials.jsonl");
  const auto first = nlohmann::json::parse(trials.substr(0, trials.find('\n')));
  EXPECT_TRUE(first["redo_of"].is_null());
  EXPECT_EQ(first["outcome_closest_m"].get<double>(), 0.0123);
  const std::string events = zip.read("events.jsonl");
  EXPECT_EQ(nlohmann::json::parse(events.substr(0, events.find('\n')))["detail"], "a, \"quoted\"\nline");
}

TEST_F(ExporterTest, EachSessionsProvenanceIsExportedAndDescribed) {
  {
    storage::Database db(db_path_);
    db.exec(
        "INSERT INTO session_provenance(session_id, server_version, config_sha256, tau_v_ms, link, input_device, "
        "stereo_mode, recorded_at) VALUES "
        "(1, '0.1.0', printf('%064d', 1), 100.0, '{\"agent\":\"127.0.0.1:7100\"}', 'haptic', 'anaglyph', '2026-12-12T10:00:00Z'),"
        "(2, '0.1.0', printf('%064d', 2), 250.0, '{}', NULL, NULL, '2026-12-12T11:00:00Z');");
  }
  test::ZipReader zip(run_export(Scope::study_session, 1));
  const Rows rows = csv(zip, "session_provenance.csv");
  ASSERT_EQ(rows.size(), 2u);  // session 1's row only
  EXPECT_EQ(rows[0], table_columns("session_provenance"));
  EXPECT_EQ(rows[1][3], "100");
  EXPECT_EQ(rows[1][4], "{\"agent\":\"127.0.0.1:7100\"}");
  EXPECT_EQ(rows[1][6], "anaglyph");
  std::size_t described = 0;
  for (const auto& row : csv(zip, "data_dictionary.csv")) {
    if (row.at(0) != "session_provenance") continue;
    EXPECT_FALSE(row.at(5).starts_with("not described")) << row.at(1);
    ++described;
  }
  EXPECT_EQ(described, 8u);
}

TEST_F(ExporterTest, AMissingScopeIsAnErrorNamingIt) {
  storage::Database db(db_path_);
  EXPECT_TRUE(scope_exists(db, Scope::trial, 2));
  EXPECT_FALSE(scope_exists(db, Scope::trial, 3));
  ExportProgress progress;
  try {
    (void)write_export(db_path_, ExportRequest{Scope::study, 9, Format::csv}, dir_ / "x.zip", progress);
    FAIL() << "no error";
  } catch (const std::exception& e) {
    EXPECT_EQ(std::string(e.what()), "study 9 does not exist");
  }
}

TEST_F(ExporterTest, JobsFinishOnTheirOwnThreadAndAreListedAgainAfterARestart) {
  const fs::path exports = dir_ / "exports";
  std::int64_t id = 0;
  {
    ExportJobs jobs(db_path_, exports);
    const auto started = jobs.start(ExportRequest{Scope::trial, 2, Format::jsonl});
    id = started["id"];
    EXPECT_EQ(started["state"], "running");
    EXPECT_EQ(started["file"], "/api/exports/" + std::to_string(id) + "/file");
    for (int i = 0; i < 500 && jobs.job_json(id)->at("state") == "running"; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    const auto done = *jobs.job_json(id);
    ASSERT_EQ(done["state"], "done") << done.dump();
    EXPECT_EQ(done["rows_done"], done["rows_total"]);
    EXPECT_GT(done["rows_total"].get<int>(), 11);
    const auto file = jobs.file(id);
    EXPECT_EQ(file.state, ExportJobs::FileState::ready);
    EXPECT_EQ(file.path, exports / (std::to_string(id) + "-trial-2.zip"));
    EXPECT_EQ(file.download_name, "leadtime-trial-2-jsonl.zip");
    try {
      (void)jobs.start(ExportRequest{Scope::study_session, 5, Format::csv});
      FAIL() << "no error";
    } catch (const ExportError& e) {
      EXPECT_EQ(e.kind(), ExportError::Kind::not_found);
    }
  }
  // A file a stopped server left half written.
  std::ofstream(exports / "7-study-1.zip.part") << "partial";
  ExportJobs again(db_path_, exports);
  const auto listed = again.list_json()["exports"];
  ASSERT_EQ(listed.size(), 2u);
  EXPECT_EQ(listed[0]["id"], id);
  EXPECT_EQ(listed[0]["state"], "done");
  EXPECT_EQ(listed[0]["format"], "jsonl");
  EXPECT_EQ(listed[0]["rows_total"], listed[0]["rows_done"]);
  EXPECT_EQ(listed[1]["state"], "failed");
  EXPECT_NE(listed[1]["error"].get<std::string>().find("interrupted"), std::string::npos);
  EXPECT_FALSE(fs::exists(exports / "7-study-1.zip.part"));
  // New exports number on from the highest found.
  EXPECT_EQ(again.start(ExportRequest{Scope::study, 1, Format::csv})["id"], 8);
}

}  // namespace
}  // namespace leadtime::server::exports
