#include "server/experiments/study_repository.hpp"

#include <array>

#include "server/storage/named_row.hpp"
#include "shared/core/error.hpp"

namespace leadtime::server::experiments {
namespace {

using Kind = StudyError::Kind;
using storage::NamedRow;

constexpr const char* study_select =
    "SELECT s.id AS id, s.name AS name, s.protocol_name AS protocol_name, s.protocol_json AS protocol_json, "
    "s.seed AS seed, s.status AS status, s.created_at AS created_at, "
    "(SELECT COUNT(*) FROM subjects WHERE study_id = s.id) AS subjects FROM studies s";

Study study_row(const NamedRow& r) {
  Study s;
  s.id = r.integer("id");
  s.name = r.text("name");
  s.protocol_name = r.text("protocol_name");
  s.protocol_json = r.text("protocol_json");
  s.seed = r.integer("seed");
  s.status = stored_value<RecordStatus>(r.text("status"), "studies.status");
  s.created_at = r.text("created_at");
  s.subjects = r.integer("subjects");
  return s;
}

constexpr const char* subject_select =
    "SELECT id, study_id, code, age, sex, handedness, familiarity_ball_sports, familiarity_video_games, "
    "familiarity_rc_models, stereo_eye_separation_mm, stereo_zero_parallax_m, stereo_screen_width_m, stereo_mode, "
    "status, created_at FROM subjects";

std::optional<int> optional_int(const NamedRow& r, std::string_view column) {
  const auto v = r.optional_integer(column);
  return v ? std::optional(static_cast<int>(*v)) : std::nullopt;
}

template <typename E>
std::optional<E> optional_value(const NamedRow& r, std::string_view column) {
  const auto text = r.optional_text(column);
  return text ? std::optional(stored_value<E>(*text, "subjects." + std::string(column))) : std::nullopt;
}

Subject subject_row(const NamedRow& r) {
  Subject s;
  s.id = r.integer("id");
  s.study_id = r.integer("study_id");
  s.code = r.text("code");
  SubjectAnswers& a = s.answers;
  a.age = optional_int(r, "age");
  a.sex = optional_value<Sex>(r, "sex");
  a.handedness = optional_value<Handedness>(r, "handedness");
  a.familiarity = {optional_int(r, "familiarity_ball_sports"), optional_int(r, "familiarity_video_games"),
                   optional_int(r, "familiarity_rc_models")};
  a.stereo = {r.optional_real("stereo_eye_separation_mm"), r.optional_real("stereo_zero_parallax_m"),
              r.optional_real("stereo_screen_width_m"), optional_value<StereoMode>(r, "stereo_mode")};
  s.status = stored_value<RecordStatus>(r.text("status"), "subjects.status");
  s.created_at = r.text("created_at");
  return s;
}

// Each field of an identity by its column's name: its value in `now` and in `was`.
struct IdentityField {
  const char* name;
  const std::optional<std::string>& now;
  const std::optional<std::string>& was;
};
std::array<IdentityField, 4> identity_fields(const SubjectIdentity& now, const SubjectIdentity& was) {
  return {{{"full_name", now.full_name, was.full_name},
           {"contact", now.contact, was.contact},
           {"consent_given_at", now.consent_given_at, was.consent_given_at},
           {"consent_document", now.consent_document, was.consent_document}}};
}

template <typename E>
std::optional<std::string> optional_name(const std::optional<E>& value) {
  return value ? std::optional(std::string(name_of(*value))) : std::nullopt;
}

}  // namespace

void step_to_row(storage::Statement& row, std::int64_t id, std::string_view what) {
  row.bind(1, id);
  if (!row.step()) throw StudyError(Kind::not_found, "no " + std::string(what) + " " + std::to_string(id));
}

StudyRepository::StudyRepository(storage::Database& db, std::vector<Protocol> protocols)
    : db_(db), protocols_(std::move(protocols)) {}

const Protocol* StudyRepository::find_protocol(std::string_view name) const noexcept {
  for (const auto& p : protocols_) {
    if (p.name == name) return &p;
  }
  return nullptr;
}

Study StudyRepository::create_study(const NewStudy& study) {
  storage::Statement taken(db_, "SELECT id FROM studies WHERE name = ?");
  taken.bind(1, std::string_view(study.name));
  if (taken.step()) {
    throw StudyError(Kind::conflict, "a study named '" + study.name + "' exists already (id " +
                                         std::to_string(NamedRow(taken).integer("id")) + ")");
  }
  storage::Statement insert(db_,
                            "INSERT INTO studies(name, protocol_name, protocol_json, seed) VALUES (?, ?, ?, ?) "
                            "RETURNING id");
  insert.bind(1, std::string_view(study.name))
      .bind(2, std::string_view(study.protocol.name))
      .bind(3, std::string_view(protocol_json(study.protocol).dump()))
      .bind(4, study.seed);
  if (!insert.step()) throw Error("the database did not return the new study");
  return this->study(NamedRow(insert).integer("id"));
}

std::vector<Study> StudyRepository::studies() {
  storage::Statement q(db_, std::string(study_select) + " ORDER BY s.id");
  std::vector<Study> list;
  while (q.step()) list.push_back(study_row(NamedRow(q)));
  return list;
}

Study StudyRepository::study(std::int64_t id) {
  storage::Statement q(db_, std::string(study_select) + " WHERE s.id = ?");
  step_to_row(q, id, "study");
  return study_row(NamedRow(q));
}

void StudyRepository::require_study(std::int64_t id, bool taking_subjects) {
  storage::Statement q(db_, "SELECT status FROM studies WHERE id = ?");
  step_to_row(q, id, "study");
  if (taking_subjects &&
      stored_value<RecordStatus>(NamedRow(q).text("status"), "studies.status") != RecordStatus::active) {
    throw StudyError(Kind::conflict, "study " + std::to_string(id) + " is archived: it takes no new subjects");
  }
}

void StudyRepository::delete_study(std::int64_t id) {
  const Study s = study(id);
  if (s.subjects > 0) {
    throw StudyError(Kind::conflict, "study " + std::to_string(id) + " has " + std::to_string(s.subjects) +
                                         " subjects: it is kept; archive it instead (POST /api/studies/" +
                                         std::to_string(id) + "/archive)");
  }
  storage::Statement del(db_, "DELETE FROM studies WHERE id = ?");
  del.bind(1, id).run();
}

Study StudyRepository::archive_study(std::int64_t id) {
  require_study(id, false);
  storage::Statement up(db_, "UPDATE studies SET status = ? WHERE id = ?");
  up.bind(1, name_of(RecordStatus::archived)).bind(2, id).run();
  return study(id);
}

Protocol StudyRepository::study_protocol(std::int64_t study_id) {
  storage::Statement q(db_, "SELECT protocol_json FROM studies WHERE id = ?");
  step_to_row(q, study_id, "study");
  return parse_protocol(NamedRow(q).text("protocol_json"), "study " + std::to_string(study_id) + "'s protocol");
}

Subject StudyRepository::create_subject(std::int64_t study_id, const std::string& code, const SubjectFields& fields,
                                        std::string_view changed_by) {
  require_study(study_id, true);
  storage::Transaction tx(db_);
  storage::Statement taken(db_, "SELECT id FROM subjects WHERE study_id = ? AND code = ?");
  taken.bind(1, study_id).bind(2, std::string_view(code));
  if (taken.step()) {
    throw StudyError(Kind::conflict, "study " + std::to_string(study_id) + " has a subject '" + code +
                                         "' already (id " + std::to_string(NamedRow(taken).integer("id")) + ")");
  }
  taken.reset();
  storage::Statement insert(db_, "INSERT INTO subjects(study_id, code) VALUES (?, ?) RETURNING id");
  insert.bind(1, study_id).bind(2, std::string_view(code));
  if (!insert.step()) throw Error("the database did not return the new subject");
  const std::int64_t id = NamedRow(insert).integer("id");
  insert.reset();  // done with: a statement still stepping would hold the commit back
  write_subject_fields(id, fields, changed_by);
  tx.commit();
  return subject(id);
}

std::vector<Subject> StudyRepository::subjects(std::int64_t study_id) {
  require_study(study_id, false);
  storage::Statement q(db_, std::string(subject_select) + " WHERE study_id = ? ORDER BY id");
  q.bind(1, study_id);
  std::vector<Subject> list;
  while (q.step()) list.push_back(subject_row(NamedRow(q)));
  return list;
}

Subject StudyRepository::subject(std::int64_t id) {
  storage::Statement q(db_, std::string(subject_select) + " WHERE id = ?");
  step_to_row(q, id, "subject");
  Subject s = subject_row(NamedRow(q));
  storage::Statement who(db_,
                         "SELECT consent_given_at IS NOT NULL AS consent FROM subject_identities WHERE subject_id = ?");
  who.bind(1, id);
  s.consent_recorded = who.step() && NamedRow(who).integer("consent") != 0;
  return s;
}

Subject StudyRepository::update_subject(std::int64_t id, const SubjectFields& fields, std::string_view changed_by) {
  (void)subject(id);
  storage::Transaction tx(db_);
  write_subject_fields(id, fields, changed_by);
  tx.commit();
  return subject(id);
}

void StudyRepository::write_subject_fields(std::int64_t id, const SubjectFields& fields, std::string_view changed_by) {
  const SubjectAnswers& a = fields.answers;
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
  bind_or_null(up, 1, a.age);
  bind_or_null(up, 2, optional_name(a.sex));
  bind_or_null(up, 3, optional_name(a.handedness));
  bind_or_null(up, 4, a.familiarity.ball_sports);
  bind_or_null(up, 5, a.familiarity.video_games);
  bind_or_null(up, 6, a.familiarity.rc_models);
  bind_or_null(up, 7, a.stereo.eye_separation_mm);
  bind_or_null(up, 8, a.stereo.zero_parallax_m);
  bind_or_null(up, 9, a.stereo.screen_width_m);
  bind_or_null(up, 10, optional_name(a.stereo.mode));
  up.bind(11, id).run();
  if (fields.identity) write_identity(id, *fields.identity, changed_by);
}

void StudyRepository::write_identity(std::int64_t id, const SubjectIdentity& who, std::string_view changed_by) {
  // The history first, from the identity as it is before the change.
  const SubjectIdentity before = identity(id);
  storage::Statement change(db_,
                            "INSERT INTO subject_identity_changes(subject_id, changed_by, field, old_value, new_value) "
                            "VALUES (?, ?, ?, ?, ?)");
  for (const auto& [field, now, was] : identity_fields(who, before)) {
    if (!now || now == was) continue;
    change.bind(1, id).bind(2, changed_by).bind(3, std::string_view(field));
    bind_or_null(change, 4, was);
    change.bind(5, std::string_view(*now)).run();
  }
  storage::Statement upsert(db_,
                            "INSERT INTO subject_identities(subject_id, full_name, contact, consent_given_at, "
                            "consent_document) VALUES (?, ?, ?, ?, ?) ON CONFLICT(subject_id) DO UPDATE SET "
                            "full_name = COALESCE(excluded.full_name, full_name), "
                            "contact = COALESCE(excluded.contact, contact), "
                            "consent_given_at = COALESCE(excluded.consent_given_at, consent_given_at), "
                            "consent_document = COALESCE(excluded.consent_document, consent_document)");
  upsert.bind(1, id);
  bind_or_null(upsert, 2, who.full_name);
  bind_or_null(upsert, 3, who.contact);
  bind_or_null(upsert, 4, who.consent_given_at);
  bind_or_null(upsert, 5, who.consent_document);
  upsert.run();
}

std::vector<IdentityChange> StudyRepository::identity_history(std::int64_t subject_id) {
  (void)subject(subject_id);
  storage::Statement q(db_,
                       "SELECT id, changed_at, changed_by, field, old_value, new_value FROM subject_identity_changes "
                       "WHERE subject_id = ? ORDER BY id");
  q.bind(1, subject_id);
  std::vector<IdentityChange> list;
  while (q.step()) {
    const NamedRow r(q);
    list.push_back({r.integer("id"), r.text("changed_at"), r.text("changed_by"), r.text("field"),
                    r.optional_text("old_value"), r.text("new_value")});
  }
  return list;
}

SubjectIdentity StudyRepository::identity(std::int64_t subject_id) {
  (void)subject(subject_id);
  storage::Statement q(db_,
                       "SELECT full_name, contact, consent_given_at, consent_document FROM subject_identities "
                       "WHERE subject_id = ?");
  q.bind(1, subject_id);
  SubjectIdentity who;
  if (q.step()) {
    const NamedRow r(q);
    who = {r.optional_text("full_name"), r.optional_text("contact"), r.optional_text("consent_given_at"),
           r.optional_text("consent_document")};
  }
  return who;
}

void StudyRepository::delete_subject(std::int64_t id) {
  (void)subject(id);
  storage::Statement scheduled(db_, "SELECT COUNT(*) AS assignments FROM square_assignments WHERE subject_id = ?");
  scheduled.bind(1, id);
  if (scheduled.step() && NamedRow(scheduled).integer("assignments") > 0) {
    throw StudyError(Kind::conflict, "subject " + std::to_string(id) +
                                         " has a schedule: it is kept; archive it instead (POST /api/subjects/" +
                                         std::to_string(id) + "/archive)");
  }
  storage::Transaction tx(db_);
  storage::Statement history(db_, "DELETE FROM subject_identity_changes WHERE subject_id = ?");
  history.bind(1, id).run();
  storage::Statement who(db_, "DELETE FROM subject_identities WHERE subject_id = ?");
  who.bind(1, id).run();
  storage::Statement del(db_, "DELETE FROM subjects WHERE id = ?");
  del.bind(1, id).run();
  tx.commit();
}

Subject StudyRepository::archive_subject(std::int64_t id) {
  (void)subject(id);
  storage::Statement up(db_, "UPDATE subjects SET status = ? WHERE id = ?");
  up.bind(1, name_of(RecordStatus::archived)).bind(2, id).run();
  return subject(id);
}

}  // namespace leadtime::server::experiments
