#include "server/experiments/study_repository.hpp"

#include <gtest/gtest.h>

#include "server/storage/migrations.hpp"
#include "tests/support/study_refusal.hpp"

namespace leadtime::server::experiments {
namespace {

class StudyRepositoryTest : public ::testing::Test {
 protected:
  void SetUp() override { (void)storage::apply_migrations(db_, LEADTIME_MIGRATIONS_DIR); }

  [[nodiscard]] Study make_study(const std::string& name, const std::string& protocol = "experiment-3") {
    return repo_.create_study(NewStudy{name, *repo_.find_protocol(protocol), 11});
  }

  [[nodiscard]] std::int64_t rows(const std::string& sql) {
    storage::Statement q(db_, sql);
    return q.step() ? q.column_int(0) : -1;
  }

  storage::Database db_{":memory:"};
  StudyRepository repo_{db_, load_protocol_directory(LEADTIME_PROTOCOLS_DIR)};
};

TEST_F(StudyRepositoryTest, AStudyKeepsItsProtocolWholeAndItsNameOnce) {
  ASSERT_EQ(repo_.protocols().size(), 5u);
  EXPECT_EQ(repo_.find_protocol("experiment-9"), nullptr);
  const Study s = make_study("Exp 3");
  EXPECT_EQ(s.id, 1);
  EXPECT_EQ(s.protocol_name, "experiment-3");
  EXPECT_EQ(s.seed, 11);
  EXPECT_EQ(s.status, RecordStatus::active);
  EXPECT_EQ(s.subjects, 0);
  EXPECT_FALSE(s.created_at.empty());
  // Stored as the protocol file format: it reads back to the same plan.
  const Protocol stored = repo_.study_protocol(s.id);
  EXPECT_EQ(stored.conditions.size(), 3u);
  EXPECT_EQ(stored.trials_per_subject(), 164);
  EXPECT_EQ(stored.recorded_trials_per_subject(), 108);
  EXPECT_EQ(study_refusal_of([&] { (void)make_study("Exp 3", "experiment-4"); }, StudyError::Kind::conflict),
            "a study named 'Exp 3' exists already (id 1)");
  const Study other = make_study("Exp 4", "experiment-4");
  const auto all = repo_.studies();
  ASSERT_EQ(all.size(), 2u);
  EXPECT_EQ(all[0].id, s.id);
  EXPECT_EQ(all[1].id, other.id);
  EXPECT_EQ(study_refusal_of([&] { (void)repo_.study(99); }, StudyError::Kind::not_found), "no study 99");
}

TEST_F(StudyRepositoryTest, ASubjectsAnswersAreTypedAndItsIdentityIsApart) {
  const Study s = make_study("answers");
  SubjectFields fields;
  fields.answers.age = 27;
  fields.answers.sex = Sex::female;
  fields.answers.handedness = Handedness::left;
  fields.answers.familiarity = {3, 1, 0};
  fields.answers.stereo = {61.5, 3.0, 0.52, StereoMode::side_by_side};
  fields.identity = SubjectIdentity{"Ada Example", "ada@example.org", "2026-12-12", "form v2"};
  const Subject made = repo_.create_subject(s.id, "S01", fields, "experimenter");
  EXPECT_EQ(made.code, "S01");
  EXPECT_EQ(made.answers.age, 27);
  EXPECT_EQ(made.answers.sex, Sex::female);
  EXPECT_EQ(made.answers.handedness, Handedness::left);
  EXPECT_EQ(made.answers.familiarity.ball_sports, 3);
  EXPECT_EQ(made.answers.familiarity.rc_models, 0);
  EXPECT_DOUBLE_EQ(*made.answers.stereo.eye_separation_mm, 61.5);
  EXPECT_EQ(made.answers.stereo.mode, StereoMode::side_by_side);
  EXPECT_EQ(made.consent_recorded, true);
  // The stored text is the API's.
  EXPECT_EQ(rows("SELECT COUNT(*) FROM subjects WHERE stereo_mode = 'side-by-side' AND sex = 'female'"), 1);
  EXPECT_EQ(rows("SELECT COUNT(*) FROM subject_identities WHERE full_name = 'Ada Example'"), 1);

  // An update changes what it gives and keeps the rest, identity too.
  SubjectFields change;
  change.answers.stereo.mode = StereoMode::top_bottom;
  change.identity = SubjectIdentity{std::nullopt, "ada@elsewhere.example", std::nullopt, std::nullopt};
  const Subject changed = repo_.update_subject(made.id, change, "experimenter");
  EXPECT_EQ(changed.answers.stereo.mode, StereoMode::top_bottom);
  EXPECT_DOUBLE_EQ(*changed.answers.stereo.eye_separation_mm, 61.5);
  EXPECT_EQ(changed.answers.age, 27);
  const SubjectIdentity who = repo_.identity(made.id);
  EXPECT_EQ(who.full_name, "Ada Example");
  EXPECT_EQ(who.contact, "ada@elsewhere.example");
  EXPECT_EQ(who.consent_document, "form v2");

  // A listing holds no identity and says nothing of consent.
  const Subject plain = repo_.create_subject(s.id, "S02", {}, "experimenter");
  EXPECT_EQ(plain.consent_recorded, false);
  EXPECT_FALSE(plain.answers.age.has_value());
  EXPECT_FALSE(repo_.identity(plain.id).full_name.has_value());
  const auto listed = repo_.subjects(s.id);
  ASSERT_EQ(listed.size(), 2u);
  EXPECT_FALSE(listed[0].consent_recorded.has_value());
  EXPECT_EQ(repo_.study(s.id).subjects, 2);

  EXPECT_EQ(study_refusal_of([&] { (void)repo_.create_subject(s.id, "S01", {}, "experimenter"); },
                             StudyError::Kind::conflict),
            "study 1 has a subject 'S01' already (id 1)");
  EXPECT_EQ(
      study_refusal_of([&] { (void)repo_.create_subject(77, "S09", {}, "experimenter"); }, StudyError::Kind::not_found),
      "no study 77");
  EXPECT_EQ(rows("SELECT COUNT(*) FROM subjects"), 2);
}

TEST_F(StudyRepositoryTest, EveryChangeOfAnIdentityIsKeptFieldByField) {
  const Study s = make_study("history");
  SubjectFields fields;
  fields.identity = SubjectIdentity{"Ada Example", std::nullopt, "2026-12-12", std::nullopt};
  const Subject made = repo_.create_subject(s.id, "S01", fields, "experimenter");
  // Registering: each field given, from unset.
  auto history = repo_.identity_history(made.id);
  ASSERT_EQ(history.size(), 2u);
  EXPECT_EQ(history[0].field, "full_name");
  EXPECT_FALSE(history[0].old_value.has_value());
  EXPECT_EQ(history[0].new_value, "Ada Example");
  EXPECT_EQ(history[0].changed_by, "experimenter");
  EXPECT_EQ(history[1].field, "consent_given_at");
  EXPECT_EQ(history[1].new_value, "2026-12-12");

  // A change keeps the value it replaces; a field given unchanged, or left out, adds nothing.
  SubjectFields change;
  change.identity = SubjectIdentity{"Ada Lovelace", "ada@example.org", "2026-12-12", std::nullopt};
  (void)repo_.update_subject(made.id, change, "experimenter");
  history = repo_.identity_history(made.id);
  ASSERT_EQ(history.size(), 4u);
  EXPECT_EQ(history[2].field, "full_name");
  EXPECT_EQ(history[2].old_value, "Ada Example");
  EXPECT_EQ(history[2].new_value, "Ada Lovelace");
  EXPECT_EQ(history[3].field, "contact");
  EXPECT_FALSE(history[3].old_value.has_value());
  EXPECT_LT(history[2].id, history[3].id);
  EXPECT_EQ(history[3].changed_at.size(), 24u);  // 2026-12-24T17:00:00.000Z
  (void)repo_.update_subject(made.id, change, "experimenter");
  SubjectFields answers_only;
  answers_only.answers.age = 40;
  (void)repo_.update_subject(made.id, answers_only, "experimenter");
  EXPECT_EQ(repo_.identity_history(made.id).size(), 4u);
  EXPECT_EQ(repo_.identity(made.id).full_name, "Ada Lovelace");
  // The history is the subject's own, and a missing subject has none.
  EXPECT_TRUE(repo_.identity_history(repo_.create_subject(s.id, "S02", {}, "experimenter").id).empty());
  EXPECT_EQ(study_refusal_of([&] { (void)repo_.identity_history(99); }, StudyError::Kind::not_found), "no subject 99");
  EXPECT_EQ(rows("SELECT COUNT(*) FROM subject_identity_changes"), 4);
}

TEST_F(StudyRepositoryTest, WhatHasDataIsArchivedNotDeleted) {
  const Study kept = make_study("kept");
  const Study empty = make_study("empty", "experiment-4");
  const Subject subject =
      repo_.create_subject(kept.id, "S01", SubjectFields{{}, SubjectIdentity{"Bob", {}, {}, {}}}, "experimenter");
  EXPECT_EQ(study_refusal_of([&] { repo_.delete_study(kept.id); }, StudyError::Kind::conflict),
            "study 1 has 1 subjects: it is kept; archive it instead (POST /api/studies/1/archive)");
  repo_.delete_study(empty.id);
  EXPECT_EQ(study_refusal_of([&] { (void)repo_.study(empty.id); }, StudyError::Kind::not_found), "no study 2");

  EXPECT_EQ(repo_.archive_study(kept.id).status, RecordStatus::archived);
  repo_.require_study(kept.id, false);
  EXPECT_EQ(study_refusal_of([&] { repo_.require_study(kept.id, true); }, StudyError::Kind::conflict),
            "study 1 is archived: it takes no new subjects");
  EXPECT_EQ(study_refusal_of([&] { (void)repo_.create_subject(kept.id, "S02", {}, "experimenter"); },
                             StudyError::Kind::conflict),
            "study 1 is archived: it takes no new subjects");

  // Without a schedule a subject goes, identity, its history and all; with one it is kept.
  EXPECT_EQ(rows("SELECT COUNT(*) FROM subject_identity_changes"), 1);
  repo_.delete_subject(subject.id);
  EXPECT_EQ(rows("SELECT COUNT(*) FROM subject_identities"), 0);
  EXPECT_EQ(rows("SELECT COUNT(*) FROM subject_identity_changes"), 0);
  EXPECT_EQ(study_refusal_of([&] { (void)repo_.subject(subject.id); }, StudyError::Kind::not_found), "no subject 1");
  const Study open = make_study("open", "experiment-4");
  const Subject scheduled = repo_.create_subject(open.id, "S01", {}, "experimenter");
  db_.exec("INSERT INTO square_assignments(study_id, subject_id, square_row, condition_order) VALUES (3, 2, 0, '[]')");
  EXPECT_EQ(study_refusal_of([&] { repo_.delete_subject(scheduled.id); }, StudyError::Kind::conflict),
            "subject 2 has a schedule: it is kept; archive it instead (POST /api/subjects/2/archive)");
  EXPECT_EQ(repo_.archive_subject(scheduled.id).status, RecordStatus::archived);
}

}  // namespace
}  // namespace leadtime::server::experiments
