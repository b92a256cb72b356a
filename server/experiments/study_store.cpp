#include "server/experiments/study_store.hpp"

#include <limits>
#include <random>

#include "server/experiments/latin_square.hpp"
#include "server/experiments/schedule.hpp"

#include "server/config/json_fields.hpp"
#include "shared/core/error.hpp"

namespace leadtime::server::experiments {
namespace {

using nlohmann::json;
using Kind = StudyError::Kind;

json block_json(const BlockShape& b) {
  json j{{"practice_trials", b.practice_trials},
         {"recorded_sets", b.recorded_sets},
         {"trials_per_set", b.trials_per_set},
         {"pause_s", b.pause_s}};
  if (!b.pause_message.empty()) j["pause_message"] = b.pause_message;
  return j;
}

// Reads a body's fields, turning a JsonFields fault into a 400.
template <typename F>
auto checked(F&& f) {
  try {
    return f();
  } catch (const Error& e) {
    throw StudyError(Kind::bad_request, e.what());
  }
}

bool is_code(const std::string& s) {
  if (s.empty() || s.size() > 32) return false;
  for (const char c : s) {
    if (!((c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '-' || c == '_')) {
      return false;
    }
  }
  return true;
}

std::optional<std::string> one_of(JsonFields& f, const char* key, std::initializer_list<const char*> values) {
  const auto v = f.text(key, 32);
  if (!v) return std::nullopt;
  std::string allowed;
  for (const char* a : values) {
    if (*v == a) return v;
    allowed += (allowed.empty() ? "\"" : ", \"") + std::string(a) + "\"";
  }
  f.fail(key, "must be one of " + allowed);
}

void bind_optional(storage::Statement& s, int index, const std::optional<double>& v) {
  if (v) {
    s.bind(index, *v);
  } else {
    s.bind_null(index);
  }
}

void bind_optional(storage::Statement& s, int index, const std::optional<long long>& v) {
  if (v) {
    s.bind(index, static_cast<std::int64_t>(*v));
  } else {
    s.bind_null(index);
  }
}

void bind_optional(storage::Statement& s, int index, const std::optional<std::string>& v) {
  if (v) {
    s.bind(index, std::string_view(*v));
  } else {
    s.bind_null(index);
  }
}

json nullable_int(const storage::Statement& s, int i) {
  return s.column_is_null(i) ? json(nullptr) : json(s.column_int(i));
}
json nullable_double(const storage::Statement& s, int i) {
  return s.column_is_null(i) ? json(nullptr) : json(s.column_double(i));
}
json nullable_text(const storage::Statement& s, int i) {
  return s.column_is_null(i) ? json(nullptr) : json(s.column_text(i));
}

constexpr const char* subject_columns =
    "id, study_id, code, age, sex, handedness, familiarity_ball_sports, familiarity_video_games, "
    "familiarity_rc_models, stereo_eye_separation_mm, stereo_zero_parallax_m, stereo_screen_width_m, stereo_mode, "
    "status, created_at";

json subject_row(const storage::Statement& s) {
  return json{{"id", s.column_int(0)},
              {"study_id", s.column_int(1)},
              {"code", s.column_text(2)},
              {"age", nullable_int(s, 3)},
              {"sex", nullable_text(s, 4)},
              {"handedness", nullable_text(s, 5)},
              {"familiarity",
               {{"ball_sports", nullable_int(s, 6)}, {"video_games", nullable_int(s, 7)}, {"rc_models", nullable_int(s, 8)}}},
              {"stereo",
               {{"eye_separation_mm", nullable_double(s, 9)},
                {"zero_parallax_m", nullable_double(s, 10)},
                {"screen_width_m", nullable_double(s, 11)},
                {"mode", nullable_text(s, 12)}}},
              {"status", s.column_text(13)},
              {"created_at", s.column_text(14)}};
}

json study_row(const storage::Statement& s) {
  return json{{"id", s.column_int(0)},         {"name", s.column_text(1)},
              {"protocol_name", s.column_text(2)}, {"protocol", json::parse(s.column_text(3))},
              {"seed", s.column_int(4)},       {"status", s.column_text(5)},
              {"created_at", s.column_text(6)}, {"subjects", s.column_int(7)}};
}

constexpr const char* study_select =
    "SELECT s.id, s.name, s.protocol_name, s.protocol_json, s.seed, s.status, s.created_at, "
    "(SELECT COUNT(*) FROM subjects WHERE study_id = s.id) FROM studies s";

}  // namespace

json protocol_json(const Protocol& p) {
  json j{{"format", "leadtime-protocol 1"},
         {"name", p.name},
         {"title", p.title},
         {"description", p.description},
         {"task", to_string(p.task)},
         {"robot", to_string(p.robot)},
         {"instruction", to_string(p.instruction)},
         {"counterbalance", p.counterbalance},
         {"virtual_delay_ms", p.virtual_delay_ms},
         {"redo_missed", p.redo_missed}};
  if (!p.link_emulation.empty()) j["link_emulation"] = p.link_emulation;
  if (p.task == Task::catching) {
    j["balls"] = to_string(p.balls);
    j["arm_dynamics"] = to_string(p.arm_dynamics);
    if (!p.launcher_pattern.empty()) j["launcher_pattern"] = p.launcher_pattern;
    if (!p.recorded_balls.empty()) j["recorded_balls"] = p.recorded_balls;
  } else {
    j["course_map"] = p.course_map;
    j["course_time_limit_s"] = p.course_time_limit_s;
  }
  if (p.familiarisation) j["familiarisation"] = block_json(*p.familiarisation);
  json conditions = json::array();
  for (const auto& c : p.conditions) {
    json cj = block_json(c.block);
    cj["system"] = c.system;
    cj["interface"] = c.interface;
    conditions.push_back(cj);
  }
  j["conditions"] = conditions;
  return j;
}

StudyStore::StudyStore(storage::Database& db, std::vector<Protocol> protocols)
    : db_(db), protocols_(std::move(protocols)) {
  recover_interrupted();
}

void StudyStore::recover_interrupted() {
  storage::Transaction tx(db_);
  db_.exec(
      "INSERT INTO notes(study_session_id, text) SELECT id, 'interrupted: the server stopped while this session ran; "
      "its running trial was aborted and it resumes at its next trial' FROM study_sessions WHERE state = 'running';"
      "UPDATE trials SET state = 'aborted' WHERE state = 'running';"
      "UPDATE study_sessions SET state = 'paused' WHERE state = 'running';",
      "recovering study sessions left running");
  tx.commit();
}

const Protocol* StudyStore::find_protocol(const std::string& name) const noexcept {
  for (const auto& p : protocols_) {
    if (p.name == name) return &p;
  }
  return nullptr;
}

json StudyStore::protocols_json() const {
  json list = json::array();
  for (const auto& p : protocols_) {
    json j = protocol_json(p);
    j["trials_per_subject"] = p.trials_per_subject();
    j["recorded_trials_per_subject"] = p.recorded_trials_per_subject();
    list.push_back(j);
  }
  return json{{"protocols", list}};
}

json StudyStore::create_study(const json& body) {
  std::string name;
  Protocol protocol;
  std::int64_t seed = 0;
  checked([&] {
    JsonFields f(body, "");
    name = f.required_text("name", 200);
    if (name.find_first_not_of(" \t") == std::string::npos) f.fail("name", "must not be blank");
    const auto template_name = f.text("protocol", 64);
    const json* definition = f.object("protocol_definition");
    if (template_name.has_value() == (definition != nullptr)) {
      f.fail("protocol", "name a protocol template (GET /api/protocols) or give a \"protocol_definition\", one of the two");
    }
    if (template_name) {
      const Protocol* p = find_protocol(*template_name);
      if (p == nullptr) f.fail("protocol", "'" + *template_name + "' is not a protocol template (GET /api/protocols)");
      protocol = *p;
    } else {
      protocol = parse_protocol(definition->dump(), "field 'protocol_definition'");
    }
    seed = f.integer("seed", 0, 2147483647).value_or(static_cast<long long>(std::random_device{}() & 0x7fffffff));
    f.finish();
    return 0;
  });
  storage::Statement taken(db_, "SELECT id FROM studies WHERE name = ?");
  taken.bind(1, std::string_view(name));
  if (taken.step()) {
    throw StudyError(Kind::conflict, "a study named '" + name + "' exists already (id " +
                                         std::to_string(taken.column_int(0)) + ")");
  }
  storage::Statement insert(db_,
                            "INSERT INTO studies(name, protocol_name, protocol_json, seed) VALUES (?, ?, ?, ?) "
                            "RETURNING id");
  insert.bind(1, std::string_view(name))
      .bind(2, std::string_view(protocol.name))
      .bind(3, std::string_view(protocol_json(protocol).dump()))
      .bind(4, seed);
  if (!insert.step()) throw Error("the database did not return the new study");
  return study(insert.column_int(0));
}

json StudyStore::list_studies() {
  storage::Statement q(db_, std::string(study_select) + " ORDER BY s.id");
  json list = json::array();
  while (q.step()) list.push_back(study_row(q));
  return json{{"studies", list}};
}

json StudyStore::study(std::int64_t id) {
  storage::Statement q(db_, std::string(study_select) + " WHERE s.id = ?");
  q.bind(1, id);
  if (!q.step()) throw StudyError(Kind::not_found, "no study " + std::to_string(id));
  return study_row(q);
}

void StudyStore::require_study(std::int64_t id, bool active) {
  storage::Statement q(db_, "SELECT status FROM studies WHERE id = ?");
  q.bind(1, id);
  if (!q.step()) throw StudyError(Kind::not_found, "no study " + std::to_string(id));
  if (active && q.column_text(0) != "active") {
    throw StudyError(Kind::conflict, "study " + std::to_string(id) + " is archived: it takes no new subjects");
  }
}

void StudyStore::delete_study(std::int64_t id) {
  const json s = study(id);
  if (s["subjects"].get<std::int64_t>() > 0) {
    throw StudyError(Kind::conflict, "study " + std::to_string(id) + " has " + std::to_string(s["subjects"].get<std::int64_t>()) +
                                         " subjects: it is kept; archive it instead (POST /api/studies/" +
                                         std::to_string(id) + "/archive)");
  }
  storage::Statement del(db_, "DELETE FROM studies WHERE id = ?");
  del.bind(1, id).run();
}

json StudyStore::archive_study(std::int64_t id) {
  require_study(id, false);
  storage::Statement up(db_, "UPDATE studies SET status = 'archived' WHERE id = ?");
  up.bind(1, id).run();
  return study(id);
}

void StudyStore::write_subject_fields(std::int64_t id, const json& body, bool creating) {
  struct Fields {
    std::optional<long long> age;
    std::optional<std::string> sex, handedness, stereo_mode;
    std::optional<long long> ball_sports, video_games, rc_models;
    std::optional<double> eye_separation_mm, zero_parallax_m, screen_width_m;
    bool has_familiarity = false, has_stereo = false, has_identity = false;
    std::optional<std::string> full_name, contact, consent_given_at, consent_document;
  } v;
  checked([&] {
    JsonFields f(body, "");
    if (creating) {
      const std::string code = f.required_text("code", 32);
      if (!is_code(code)) f.fail("code", "must be 1–32 letters, digits, '-' or '_' (a pseudonym, not a name)");
    } else if (f.any("code") != nullptr) {
      f.fail("code", "cannot change: it names the subject in every record");
    }
    v.age = f.integer("age", 5, 120);
    v.sex = one_of(f, "sex", {"female", "male", "other", "undisclosed"});
    v.handedness = one_of(f, "handedness", {"right", "left", "ambidextrous"});
    if (const json* fam = f.object("familiarity")) {
      JsonFields g(*fam, "familiarity: ");
      v.has_familiarity = true;
      v.ball_sports = g.integer("ball_sports", 0, 4);
      v.video_games = g.integer("video_games", 0, 4);
      v.rc_models = g.integer("rc_models", 0, 4);
      g.finish();
    }
    if (const json* st = f.object("stereo")) {
      JsonFields g(*st, "stereo: ");
      v.has_stereo = true;
      // The console's stereo panel takes the same ranges (web/src/stereo_settings.js).
      v.eye_separation_mm = g.number("eye_separation_mm", 10.0, 100.0);
      v.zero_parallax_m = g.number("zero_parallax_m", 0.2, 50.0);
      v.screen_width_m = g.number("screen_width_m", 0.05, 20.0);
      v.stereo_mode = one_of(g, "mode", {"mono", "anaglyph", "side-by-side", "cross-eyed", "top-bottom", "xr"});
      g.finish();
    }
    if (const json* idj = f.object("identity")) {
      JsonFields g(*idj, "identity: ");
      v.has_identity = true;
      v.full_name = g.text("full_name", 200);
      v.contact = g.text("contact", 200);
      v.consent_given_at = g.text("consent_given_at", 40);
      v.consent_document = g.text("consent_document", 200);
      g.finish();
    }
    f.finish();
    return 0;
  });
  // COALESCE keeps what an update leaves out.
  storage::Statement up(db_,
                        "UPDATE subjects SET age = COALESCE(?, age), sex = COALESCE(?, sex), "
                        "handedness = COALESCE(?, handedness), "
                        "familiarity_ball_sports = COALESCE(?, familiarity_ball_sports), "
                        "familiarity_video_games = COALESCE(?, familiarity_video_games), "
                        "familiarity_rc_models = COALESCE(?, familiarity_rc_models), "
                        "stereo_eye_separation_mm = COALESCE(?, stereo_eye_separation_mm), "
                        "stereo_zero_parallax_m = COALESCE(?, stereo_zero_parallax_m), "
                        "stereo_screen_width_m = COALESCE(?, stereo_screen_width_m), "
                        "stereo_mode = COALESCE(?, stereo_mode) WHERE id = ?");
  bind_optional(up, 1, v.age);
  bind_optional(up, 2, v.sex);
  bind_optional(up, 3, v.handedness);
  bind_optional(up, 4, v.ball_sports);
  bind_optional(up, 5, v.video_games);
  bind_optional(up, 6, v.rc_models);
  bind_optional(up, 7, v.eye_separation_mm);
  bind_optional(up, 8, v.zero_parallax_m);
  bind_optional(up, 9, v.screen_width_m);
  bind_optional(up, 10, v.stereo_mode);
  up.bind(11, id).run();
  if (v.has_identity) {
    storage::Statement who(db_,
                           "INSERT INTO subject_identities(subject_id, full_name, contact, consent_given_at, "
                           "consent_document) VALUES (?, ?, ?, ?, ?) ON CONFLICT(subject_id) DO UPDATE SET "
                           "full_name = COALESCE(excluded.full_name, full_name), "
                           "contact = COALESCE(excluded.contact, contact), "
                           "consent_given_at = COALESCE(excluded.consent_given_at, consent_given_at), "
                           "consent_document = COALESCE(excluded.consent_document, consent_document)");
    who.bind(1, id);
    bind_optional(who, 2, v.full_name);
    bind_optional(who, 3, v.contact);
    bind_optional(who, 4, v.consent_given_at);
    bind_optional(who, 5, v.consent_document);
    who.run();
  }
}

json StudyStore::create_subject(std::int64_t study_id, const json& body) {
  require_study(study_id, true);
  const std::string code = checked([&] {
    if (!body.is_object()) throw Error("expected a JSON object");
    const auto it = body.find("code");
    return it != body.end() && it->is_string() ? it->get<std::string>() : std::string();
  });
  storage::Transaction tx(db_);
  storage::Statement taken(db_, "SELECT id FROM subjects WHERE study_id = ? AND code = ?");
  taken.bind(1, study_id).bind(2, std::string_view(code));
  if (taken.step()) {
    throw StudyError(Kind::conflict, "study " + std::to_string(study_id) + " has a subject '" + code + "' already (id " +
                                         std::to_string(taken.column_int(0)) + ")");
  }
  taken.reset();
  storage::Statement insert(db_, "INSERT INTO subjects(study_id, code) VALUES (?, ?) RETURNING id");
  insert.bind(1, study_id).bind(2, std::string_view(code.empty() ? "-" : code));
  if (!insert.step()) throw Error("the database did not return the new subject");
  const std::int64_t id = insert.column_int(0);
  insert.reset();  // done with: a statement still stepping would hold the commit back
  write_subject_fields(id, body, true);  // checks every field; a fault rolls the insert back
  tx.commit();
  return subject(id);
}

json StudyStore::list_subjects(std::int64_t study_id) {
  require_study(study_id, false);
  storage::Statement q(db_, std::string("SELECT ") + subject_columns + " FROM subjects WHERE study_id = ? ORDER BY id");
  q.bind(1, study_id);
  json list = json::array();
  while (q.step()) list.push_back(subject_row(q));
  return json{{"subjects", list}};
}

json StudyStore::subject(std::int64_t id) {
  storage::Statement q(db_, std::string("SELECT ") + subject_columns + " FROM subjects WHERE id = ?");
  q.bind(1, id);
  if (!q.step()) throw StudyError(Kind::not_found, "no subject " + std::to_string(id));
  json s = subject_row(q);
  storage::Statement who(db_, "SELECT consent_given_at IS NOT NULL FROM subject_identities WHERE subject_id = ?");
  who.bind(1, id);
  s["consent_recorded"] = who.step() && who.column_int(0) != 0;
  return s;
}

json StudyStore::update_subject(std::int64_t id, const json& body) {
  (void)subject(id);
  storage::Transaction tx(db_);
  write_subject_fields(id, body, false);
  tx.commit();
  return subject(id);
}

json StudyStore::identity(std::int64_t subject_id) {
  (void)subject(subject_id);
  storage::Statement q(db_,
                       "SELECT full_name, contact, consent_given_at, consent_document FROM subject_identities "
                       "WHERE subject_id = ?");
  q.bind(1, subject_id);
  json j{{"subject_id", subject_id}, {"full_name", nullptr}, {"contact", nullptr}, {"consent_given_at", nullptr},
         {"consent_document", nullptr}};
  if (q.step()) {
    j["full_name"] = nullable_text(q, 0);
    j["contact"] = nullable_text(q, 1);
    j["consent_given_at"] = nullable_text(q, 2);
    j["consent_document"] = nullable_text(q, 3);
  }
  return j;
}

void StudyStore::delete_subject(std::int64_t id) {
  (void)subject(id);
  storage::Statement scheduled(db_, "SELECT COUNT(*) FROM square_assignments WHERE subject_id = ?");
  scheduled.bind(1, id);
  if (scheduled.step() && scheduled.column_int(0) > 0) {
    throw StudyError(Kind::conflict, "subject " + std::to_string(id) +
                                         " has a schedule: it is kept; archive it instead (POST /api/subjects/" +
                                         std::to_string(id) + "/archive)");
  }
  storage::Transaction tx(db_);
  storage::Statement who(db_, "DELETE FROM subject_identities WHERE subject_id = ?");
  who.bind(1, id).run();
  storage::Statement del(db_, "DELETE FROM subjects WHERE id = ?");
  del.bind(1, id).run();
  tx.commit();
}

json StudyStore::archive_subject(std::int64_t id) {
  (void)subject(id);
  storage::Statement up(db_, "UPDATE subjects SET status = 'archived' WHERE id = ?");
  up.bind(1, id).run();
  return subject(id);
}

Protocol StudyStore::study_protocol(std::int64_t study_id) {
  storage::Statement q(db_, "SELECT protocol_json FROM studies WHERE id = ?");
  q.bind(1, study_id);
  if (!q.step()) throw StudyError(Kind::not_found, "no study " + std::to_string(study_id));
  return parse_protocol(q.column_text(0), "study " + std::to_string(study_id) + "'s protocol");
}

json StudyStore::schedule_session(std::int64_t study_id, const json& body) {
  require_study(study_id, true);
  const std::int64_t subject_id = checked([&] {
    JsonFields f(body, "");
    const auto id = f.required_integer("subject_id", 1, std::numeric_limits<std::int64_t>::max());
    f.finish();
    return static_cast<std::int64_t>(id);
  });
  const json subject_json = subject(subject_id);
  if (subject_json["study_id"].get<std::int64_t>() != study_id) {
    throw StudyError(Kind::bad_request, "field 'subject_id' " + std::to_string(subject_id) + " is a subject of study " +
                                            std::to_string(subject_json["study_id"].get<std::int64_t>()) + ", not " +
                                            std::to_string(study_id));
  }
  if (subject_json["status"] != "active") throw StudyError(Kind::conflict, "subject " + std::to_string(subject_id) + " is archived");
  const Protocol protocol = study_protocol(study_id);
  storage::Transaction tx(db_);
  {
    storage::Statement open(db_,
                            "SELECT id, state FROM study_sessions WHERE subject_id = ? AND state IN "
                            "('scheduled', 'running', 'paused')");
    open.bind(1, subject_id);
    if (open.step()) {
      throw StudyError(Kind::conflict, "subject " + std::to_string(subject_id) + " has study session " +
                                           std::to_string(open.column_int(0)) + " " + open.column_text(1) +
                                           " already: finish, abort or cancel it first");
    }
  }
  // How often each row of the square is taken by the study's assignments in force.
  const std::size_t rows = latin_square_rows(protocol.conditions.size());
  std::vector<int> uses(rows, 0);
  {
    storage::Statement q(db_, "SELECT square_row, COUNT(*) FROM square_assignments WHERE study_id = ? AND status = 'active' GROUP BY square_row");
    q.bind(1, study_id);
    while (q.step()) {
      const auto row = static_cast<std::size_t>(q.column_int(0));
      if (row < rows) uses[row] = static_cast<int>(q.column_int(1));
    }
  }
  const std::size_t row = protocol.counterbalance ? least_used_row(protocol.conditions.size(), uses) : 0;
  const SessionPlan plan = plan_session(protocol, row);
  std::int64_t study_seed = 0;
  {
    storage::Statement q(db_, "SELECT seed FROM studies WHERE id = ?");
    q.bind(1, study_id);
    if (q.step()) study_seed = q.column_int(0);
  }
  const std::int64_t seed = (study_seed * 1000003 + subject_id) & 0x7fffffff;
  const std::string order = json(plan.order).dump();
  {
    storage::Statement a(db_, "INSERT INTO square_assignments(study_id, subject_id, square_row, condition_order) VALUES (?, ?, ?, ?)");
    a.bind(1, study_id).bind(2, subject_id).bind(3, static_cast<std::int64_t>(plan.square_row)).bind(4, std::string_view(order)).run();
  }
  std::int64_t id = 0;
  {
    storage::Statement s(db_,
                         "INSERT INTO study_sessions(study_id, subject_id, square_row, condition_order, seed) "
                         "VALUES (?, ?, ?, ?, ?) RETURNING id");
    s.bind(1, study_id).bind(2, subject_id).bind(3, static_cast<std::int64_t>(plan.square_row)).bind(4, std::string_view(order)).bind(5, seed);
    if (!s.step()) throw Error("the database did not return the new study session");
    id = s.column_int(0);
    s.reset();
  }
  storage::Statement block(db_,
                           "INSERT INTO blocks(study_session_id, position, kind, condition, system, interface) "
                           "VALUES (?, ?, ?, ?, ?, ?) RETURNING id");
  storage::Statement trial(db_, "INSERT INTO trials(block_id, number, set_number, recorded) VALUES (?, ?, ?, ?)");
  for (std::size_t i = 0; i < plan.blocks.size(); ++i) {
    const PlannedBlock& b = plan.blocks[i];
    block.bind(1, id)
        .bind(2, static_cast<std::int64_t>(i))
        .bind(3, std::string_view(b.familiarisation ? "familiarisation" : "condition"))
        .bind(4, std::string_view(b.condition))
        .bind(5, std::string_view(b.system))
        .bind(6, std::string_view(b.interface));
    if (!block.step()) throw Error("the database did not return the new block");
    const std::int64_t block_id = block.column_int(0);
    block.reset();
    for (const PlannedTrial& t : b.trials) {
      trial.bind(1, block_id).bind(2, static_cast<std::int64_t>(t.number)).bind(3, static_cast<std::int64_t>(t.set_number))
          .bind(4, static_cast<std::int64_t>(t.recorded ? 1 : 0)).run();
    }
  }
  tx.commit();
  return study_session(id);
}

json StudyStore::list_study_sessions(std::int64_t study_id) {
  require_study(study_id, false);
  storage::Statement q(db_, "SELECT id FROM study_sessions WHERE study_id = ? ORDER BY id");
  q.bind(1, study_id);
  std::vector<std::int64_t> ids;
  while (q.step()) ids.push_back(q.column_int(0));
  json list = json::array();
  for (const auto id : ids) list.push_back(study_session(id));
  return json{{"sessions", list}};
}

json StudyStore::study_session(std::int64_t id) {
  storage::Statement q(db_,
                       "SELECT id, study_id, subject_id, state, square_row, condition_order, seed, session_id, created_at, "
                       "started_at, ended_at FROM study_sessions WHERE id = ?");
  q.bind(1, id);
  if (!q.step()) throw StudyError(Kind::not_found, "no study session " + std::to_string(id));
  json s{{"id", q.column_int(0)},
         {"study_id", q.column_int(1)},
         {"subject_id", q.column_int(2)},
         {"state", q.column_text(3)},
         {"square_row", q.column_int(4)},
         {"condition_order", json::parse(q.column_text(5))},
         {"seed", q.column_int(6)},
         {"session_id", nullable_int(q, 7)},
         {"created_at", q.column_text(8)},
         {"started_at", nullable_text(q, 9)},
         {"ended_at", nullable_text(q, 10)}};
  storage::Statement b(db_,
                       "SELECT b.id, b.position, b.kind, b.condition, b.system, b.interface, "
                       "SUM(t.state != 'redone'), SUM(t.state = 'completed'), SUM(t.recorded = 1 AND t.state != 'redone'), "
                       "SUM(t.state = 'redone') "
                       "FROM blocks b JOIN trials t ON t.block_id = b.id WHERE b.study_session_id = ? "
                       "GROUP BY b.id ORDER BY b.position");
  b.bind(1, id);
  json blocks = json::array();
  std::int64_t trials = 0, done = 0;
  while (b.step()) {
    blocks.push_back(json{{"id", b.column_int(0)},
                          {"position", b.column_int(1)},
                          {"kind", b.column_text(2)},
                          {"condition", b.column_text(3)},
                          {"system", b.column_text(4)},
                          {"interface", b.column_text(5)},
                          {"trials", b.column_int(6)},
                          {"completed", b.column_int(7)},
                          {"recorded_trials", b.column_int(8)},
                          {"redone", b.column_int(9)}});
    trials += b.column_int(6);
    done += b.column_int(7);
  }
  s["blocks"] = blocks;
  s["progress"] = json{{"trials", trials}, {"completed", done}};
  return s;
}

json StudyStore::change_state(std::int64_t id, std::string_view action) {
  const std::string state = study_session(id)["state"].get<std::string>();
  struct Rule {
    std::string_view action, from1, from2, to;
  };
  static constexpr Rule rules[] = {{"start", "scheduled", "", "running"},   {"pause", "running", "", "paused"},
                                   {"resume", "paused", "", "running"},     {"abort", "running", "paused", "aborted"},
                                   {"cancel", "scheduled", "", "cancelled"}};
  const Rule* rule = nullptr;
  for (const auto& r : rules) {
    if (r.action == action) rule = &r;
  }
  if (rule == nullptr) throw StudyError(Kind::not_found, "no action '" + std::string(action) + "' (start, pause, resume, abort, cancel)");
  if (state != rule->from1 && state != rule->from2) {
    std::string from = "a " + std::string(rule->from1) + " one";
    if (!rule->from2.empty()) from += " or a " + std::string(rule->from2) + " one";
    throw StudyError(Kind::conflict, "study session " + std::to_string(id) + " is " + state + ": it cannot " +
                                         std::string(action) + " (only " + from + " can)");
  }
  storage::Transaction tx(db_);
  storage::Statement up(db_,
                        "UPDATE study_sessions SET state = ?, "
                        "started_at = CASE WHEN ? = 'start' THEN strftime('%Y-%m-%dT%H:%M:%fZ', 'now') ELSE started_at END, "
                        "ended_at = CASE WHEN ? IN ('abort', 'cancel') THEN strftime('%Y-%m-%dT%H:%M:%fZ', 'now') ELSE ended_at END "
                        "WHERE id = ?");
  up.bind(1, rule->to).bind(2, action).bind(3, action).bind(4, id).run();
  if (action == "abort") {
    storage::Statement t(db_,
                         "UPDATE trials SET state = 'aborted' WHERE state = 'running' AND block_id IN "
                         "(SELECT id FROM blocks WHERE study_session_id = ?)");
    t.bind(1, id).run();
  }
  if (action == "cancel") {
    // Never run: its row of the square goes back to the study.
    storage::Statement a(db_,
                         "UPDATE square_assignments SET status = 'cancelled' WHERE rowid = (SELECT a.rowid FROM "
                         "square_assignments a JOIN study_sessions s ON s.study_id = a.study_id AND s.subject_id = "
                         "a.subject_id AND s.square_row = a.square_row WHERE s.id = ? AND a.status = 'active' LIMIT 1)");
    a.bind(1, id).run();
  }
  tx.commit();
  return study_session(id);
}

json StudyStore::add_note(std::int64_t study_session_id, const json& body) {
  (void)study_session(study_session_id);
  std::string text;
  std::optional<long long> trial;
  checked([&] {
    JsonFields f(body, "");
    text = f.required_text("text", 10000);
    if (text.find_first_not_of(" \t\r\n") == std::string::npos) f.fail("text", "must not be blank");
    trial = f.integer("trial_id", 1, std::numeric_limits<std::int64_t>::max());
    f.finish();
    return 0;
  });
  if (trial) {
    storage::Statement q(db_,
                         "SELECT 1 FROM trials t JOIN blocks b ON b.id = t.block_id WHERE t.id = ? AND "
                         "b.study_session_id = ?");
    q.bind(1, static_cast<std::int64_t>(*trial)).bind(2, study_session_id);
    if (!q.step()) {
      throw StudyError(Kind::bad_request, "field 'trial_id' " + std::to_string(*trial) + " is not a trial of study session " +
                                              std::to_string(study_session_id));
    }
  }
  storage::Statement ins(db_, "INSERT INTO notes(study_session_id, trial_id, text) VALUES (?, ?, ?) RETURNING id, written_at");
  ins.bind(1, study_session_id);
  bind_optional(ins, 2, trial);
  ins.bind(3, std::string_view(text));
  if (!ins.step()) throw Error("the database did not return the new note");
  return json{{"id", ins.column_int(0)}, {"study_session_id", study_session_id}, {"trial_id", trial ? json(*trial) : json(nullptr)},
              {"written_at", ins.column_text(1)}, {"text", text}};
}

StudyStore::RunPlan StudyStore::run_plan(std::int64_t study_session_id) {
  const json session = study_session(study_session_id);
  RunPlan plan{study_protocol(session["study_id"].get<std::int64_t>()), {}};
  for (const json& b : session["blocks"]) {
    RunnerBlock block;
    block.id = b["id"].get<std::int64_t>();
    block.condition = b["condition"].get<std::string>();
    block.system = b["system"].get<std::string>();
    const BlockShape* shape = nullptr;
    if (b["kind"] == "familiarisation") {
      if (plan.protocol.familiarisation) shape = &*plan.protocol.familiarisation;
    } else {
      for (const auto& c : plan.protocol.conditions) {
        if (c.label() == block.condition) shape = &c.block;
      }
    }
    if (shape != nullptr) {
      block.pause_s = shape->pause_s;
      block.pause_message = shape->pause_message;
    }
    storage::Statement t(db_, "SELECT id, number, set_number, recorded FROM trials WHERE block_id = ? AND state = 'pending' ORDER BY number, id");
    t.bind(1, b["id"].get<std::int64_t>());
    while (t.step()) {
      block.trials.push_back({t.column_int(0), static_cast<int>(t.column_int(1)), static_cast<int>(t.column_int(2)), t.column_int(3) != 0});
    }
    plan.blocks.push_back(std::move(block));
  }
  return plan;
}

void StudyStore::bind_session(std::int64_t study_session_id, std::int64_t session_id) {
  storage::Statement up(db_, "UPDATE study_sessions SET session_id = ? WHERE id = ?");
  up.bind(1, session_id).bind(2, study_session_id).run();
}

void StudyStore::trial_started(std::int64_t trial_id, std::int64_t at_ns) {
  // In the teleoperation session its study session runs in now.
  storage::Statement up(db_,
                        "UPDATE trials SET state = 'running', started_at_ns = ?, session_id = (SELECT ss.session_id FROM "
                        "blocks b JOIN study_sessions ss ON ss.id = b.study_session_id WHERE b.id = trials.block_id) "
                        "WHERE id = ?");
  up.bind(1, at_ns).bind(2, trial_id).run();
}

std::optional<std::int64_t> StudyStore::trial_ended(std::int64_t trial_id, const RunnerActions::Ended& end, std::int64_t at_ns) {
  storage::Transaction tx(db_);
  // A completed trial that must be run again is kept as 'redone'.
  const std::string_view state = !end.completed ? "aborted" : end.redo ? "redone" : "completed";
  {
    storage::Statement up(db_, "UPDATE trials SET state = ?, ended_at_ns = ?, outcome = ? WHERE id = ?");
    up.bind(1, state).bind(2, at_ns).bind(3, std::string_view(end.outcome_json)).bind(4, trial_id).run();
  }
  std::optional<std::int64_t> replacement;
  if (end.redo) {
    storage::Statement again(db_,
                             "INSERT INTO trials(block_id, number, set_number, recorded, redo_of) SELECT block_id, number, "
                             "set_number, recorded, id FROM trials WHERE id = ? RETURNING id");
    again.bind(1, trial_id);
    if (again.step()) replacement = again.column_int(0);
    again.reset();
  }
  tx.commit();
  return replacement;
}

json StudyStore::trial(std::int64_t id) {
  storage::Statement q(db_,
                       "SELECT t.id, b.study_session_id, t.block_id, b.condition, b.system, t.number, t.set_number, "
                       "t.recorded, t.state, t.redo_of, t.started_at_ns, t.ended_at_ns, t.outcome, "
                       "(SELECT r.id FROM trials r WHERE r.redo_of = t.id), t.session_id "
                       "FROM trials t JOIN blocks b ON b.id = t.block_id WHERE t.id = ?");
  q.bind(1, id);
  if (!q.step()) throw StudyError(Kind::not_found, "no trial " + std::to_string(id));
  return json{{"id", q.column_int(0)},
              {"study_session_id", q.column_int(1)},
              {"block_id", q.column_int(2)},
              {"condition", q.column_text(3)},
              {"system", q.column_text(4)},
              {"number", q.column_int(5)},
              {"set_number", q.column_int(6)},
              {"recorded", q.column_int(7) != 0},
              {"state", q.column_text(8)},
              {"redo_of", nullable_int(q, 9)},
              {"started_at_ns", nullable_int(q, 10)},
              {"ended_at_ns", nullable_int(q, 11)},
              {"outcome", q.column_is_null(12) ? json(nullptr) : json::parse(q.column_text(12))},
              {"redone_by", nullable_int(q, 13)},
              {"session_id", nullable_int(q, 14)}};
}

json StudyStore::redo_trial(std::int64_t trial_id, const std::function<void(const Redo&)>& check) {
  const json old = trial(trial_id);
  const std::string state = old["state"].get<std::string>();
  if (state != "completed" && state != "aborted") {
    throw StudyError(Kind::conflict, "trial " + std::to_string(trial_id) + " is " + state +
                                         ": only a completed or aborted trial can be redone");
  }
  const std::int64_t study_session_id = old["study_session_id"].get<std::int64_t>();
  const std::string session_state = study_session(study_session_id)["state"].get<std::string>();
  if (session_state != "running" && session_state != "paused") {
    throw StudyError(Kind::conflict, "study session " + std::to_string(study_session_id) + " is " + session_state +
                                         ": a trial can be redone only while its session is running or paused");
  }
  storage::Transaction tx(db_);
  storage::Statement again(db_,
                           "INSERT INTO trials(block_id, number, set_number, recorded, redo_of) SELECT block_id, number, "
                           "set_number, recorded, id FROM trials WHERE id = ? RETURNING id");
  again.bind(1, trial_id);
  if (!again.step()) throw Error("the database did not return the new trial");
  const std::int64_t new_id = again.column_int(0);
  again.reset();
  Redo redo{study_session_id, old["block_id"].get<std::int64_t>(),
            RunnerTrial{new_id, static_cast<int>(old["number"].get<std::int64_t>()),
                        static_cast<int>(old["set_number"].get<std::int64_t>()), old["recorded"].get<bool>()}};
  check(redo);  // a refusal rolls the new row back with the transaction
  storage::Statement mark(db_, "UPDATE trials SET state = 'redone' WHERE id = ?");
  mark.bind(1, trial_id).run();
  tx.commit();
  return json{{"trial", trial(new_id)}, {"redone", trial(trial_id)}};
}

void StudyStore::complete_session(std::int64_t study_session_id) {
  storage::Statement up(db_,
                        "UPDATE study_sessions SET state = 'completed', ended_at = strftime('%Y-%m-%dT%H:%M:%fZ', 'now') "
                        "WHERE id = ? AND state IN ('running', 'paused')");
  up.bind(1, study_session_id).run();
}

json StudyStore::notes(std::int64_t study_session_id) {
  (void)study_session(study_session_id);
  storage::Statement q(db_, "SELECT id, trial_id, written_at, text FROM notes WHERE study_session_id = ? ORDER BY id");
  q.bind(1, study_session_id);
  json list = json::array();
  while (q.step()) {
    list.push_back(json{{"id", q.column_int(0)}, {"trial_id", nullable_int(q, 1)}, {"written_at", q.column_text(2)}, {"text", q.column_text(3)}});
  }
  return json{{"notes", list}};
}

json StudyStore::study_trials(std::int64_t study_id) {
  require_study(study_id, false);
  storage::Statement q(db_,
                       "SELECT t.id, b.study_session_id, ss.subject_id, su.code, b.id, b.position, b.kind, b.condition, "
                       "b.system, b.interface, t.number, t.set_number, t.recorded, t.state, t.redo_of, t.started_at_ns, "
                       "t.ended_at_ns, t.outcome FROM trials t JOIN blocks b ON b.id = t.block_id "
                       "JOIN study_sessions ss ON ss.id = b.study_session_id JOIN subjects su ON su.id = ss.subject_id "
                       "WHERE ss.study_id = ? ORDER BY ss.id, b.position, t.number, t.id");
  q.bind(1, study_id);
  json list = json::array();
  while (q.step()) {
    json outcome = nullptr;
    if (!q.column_is_null(17)) {
      // Written by the runner; a row that does not parse is shown as missing rather than failing the listing.
      outcome = json::parse(q.column_text(17), nullptr, false);
      if (outcome.is_discarded() || !outcome.is_object()) outcome = nullptr;
    }
    list.push_back(json{{"id", q.column_int(0)},
                        {"study_session_id", q.column_int(1)},
                        {"subject_id", q.column_int(2)},
                        {"subject_code", q.column_text(3)},
                        {"block_id", q.column_int(4)},
                        {"block_position", q.column_int(5)},
                        {"block_kind", q.column_text(6)},
                        {"condition", q.column_text(7)},
                        {"system", q.column_text(8)},
                        {"interface", q.column_text(9)},
                        {"number", q.column_int(10)},
                        {"set_number", q.column_int(11)},
                        {"recorded", q.column_int(12) != 0},
                        {"state", q.column_text(13)},
                        {"redo_of", nullable_int(q, 14)},
                        {"started_at_ns", nullable_int(q, 15)},
                        {"ended_at_ns", nullable_int(q, 16)},
                        {"outcome", outcome}});
  }
  return json{{"trials", list}};
}

}  // namespace leadtime::server::experiments
