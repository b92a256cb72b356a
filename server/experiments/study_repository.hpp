#pragma once

// Studies and their subjects in the database (migrations/0004_experiments.sql):
// a study runs one protocol, stored whole as it was when the study was made;
// a subject is a pseudonymous code within a study with the answers the
// analyses use, and whoever they are (name, contact, consent) is kept in a
// table of its own that no listing or export reads. Nothing with recorded
// data is ever deleted: archive it instead.
//
// Takes and returns the structs of study_model.hpp, checked already at the
// boundary; what conflicts with the data (a name taken, a study archived) or
// is not there is a StudyError naming it. Runs on the server's io thread
// with its own connection (small, rare writes; the recorder keeps the samples).

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "server/experiments/protocol.hpp"
#include "server/experiments/study_error.hpp"
#include "server/experiments/study_model.hpp"
#include "server/storage/database.hpp"

namespace leadtime::server::experiments {

// Binds `id` to `row`'s one parameter and steps to its row; none is
// refused as not found, naming `what` it is: "no study 7".
void step_to_row(storage::Statement& row, std::int64_t id, std::string_view what);

class StudyRepository {
 public:
  // `protocols`: the templates a study may name (load_protocol_directory).
  StudyRepository(storage::Database& db, std::vector<Protocol> protocols);

  [[nodiscard]] const std::vector<Protocol>& protocols() const noexcept { return protocols_; }
  // The template of that name, or null.
  [[nodiscard]] const Protocol* find_protocol(std::string_view name) const noexcept;

  // Refused (conflict) when a study of that name exists.
  [[nodiscard]] Study create_study(const NewStudy& study);
  [[nodiscard]] std::vector<Study> studies();
  [[nodiscard]] Study study(std::int64_t id);
  // Not found, or (`taking_subjects`) archived: refused; else nothing.
  void require_study(std::int64_t id, bool taking_subjects);
  // A study with subjects is refused (archive it); one without is deleted.
  void delete_study(std::int64_t id);
  [[nodiscard]] Study archive_study(std::int64_t id);
  // The protocol the study stored.
  [[nodiscard]] Protocol study_protocol(std::int64_t study_id);

  // Refused (conflict) when the study has a subject with that code. Its
  // identity, when given, goes to its own table. `changed_by`: the role of
  // the token writing, kept with each change of the identity.
  [[nodiscard]] Subject create_subject(std::int64_t study_id, const std::string& code, const SubjectFields& fields,
                                       std::string_view changed_by);
  [[nodiscard]] std::vector<Subject> subjects(std::int64_t study_id);
  // With consent_recorded.
  [[nodiscard]] Subject subject(std::int64_t id);
  // The answers and identity fields given change; the others stay. Each
  // identity field whose value changes is kept in its history.
  [[nodiscard]] Subject update_subject(std::int64_t id, const SubjectFields& fields, std::string_view changed_by);
  // Every field unset when none was given.
  [[nodiscard]] SubjectIdentity identity(std::int64_t subject_id);
  // Every change of its identity, oldest first.
  [[nodiscard]] std::vector<IdentityChange> identity_history(std::int64_t subject_id);
  // A subject with a schedule is refused (archive it); one without is deleted with its identity and its history.
  void delete_subject(std::int64_t id);
  [[nodiscard]] Subject archive_subject(std::int64_t id);

 private:
  void write_subject_fields(std::int64_t id, const SubjectFields& fields, std::string_view changed_by);
  void write_identity(std::int64_t id, const SubjectIdentity& who, std::string_view changed_by);

  storage::Database& db_;
  std::vector<Protocol> protocols_;
};

}  // namespace leadtime::server::experiments
