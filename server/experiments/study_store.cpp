#include "server/experiments/study_store.hpp"

#include <random>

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
    : db_(db), protocols_(std::move(protocols)) {}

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

}  // namespace leadtime::server::experiments
