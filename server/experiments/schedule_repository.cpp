#include "server/experiments/schedule_repository.hpp"

#include <nlohmann/json.hpp>
#include <unordered_map>

#include "server/experiments/latin_square.hpp"
#include "server/experiments/schedule.hpp"
#include "server/storage/named_row.hpp"
#include "shared/core/error.hpp"

namespace leadtime::server::experiments {
namespace {

using Kind = StudyError::Kind;
using std::chrono::nanoseconds;
using storage::NamedRow;

constexpr const char* now_sql = "strftime('%Y-%m-%dT%H:%M:%fZ', 'now')";

// The states `event` moves from, as an SQL list ('running', 'paused'), and
// the state it moves each of them to: one for all, in every bulk move here.
template <typename State>
struct BulkMove {
  std::string from;
  State to{};
};
template <typename State, typename Event>
BulkMove<State> bulk_move(Event event) {
  BulkMove<State> m;
  for (const State s : states_leaving_by(event)) {
    m.from += (m.from.empty() ? "'" : ", '") + std::string(name_of(s)) + "'";
    m.to = *next_state(s, event);
  }
  return m;
}

std::optional<nanoseconds> optional_ns(const NamedRow& r, std::string_view column) {
  const auto v = r.optional_integer(column);
  return v ? std::optional(nanoseconds(*v)) : std::nullopt;
}

std::vector<std::string> condition_order(const std::string& stored) {
  return nlohmann::json::parse(stored).get<std::vector<std::string>>();
}

// One trial with its block: `trial_columns` FROM trials t JOIN blocks b.
constexpr const char* trial_columns =
    "t.id AS id, b.study_session_id AS study_session_id, t.block_id AS block_id, b.condition AS condition, "
    "b.system AS system, b.interface AS interface, b.position AS block_position, b.kind AS block_kind, "
    "t.number AS number, t.set_number AS set_number, t.recorded AS recorded, t.state AS state, "
    "t.redo_of AS redo_of, "
    "t.started_at_ns AS started_at_ns, t.ended_at_ns AS ended_at_ns, t.outcome AS outcome, "
    "t.session_id AS session_id";

Trial trial_row(const NamedRow& r) {
  Trial t;
  t.id = r.integer("id");
  t.study_session_id = r.integer("study_session_id");
  t.block_id = r.integer("block_id");
  t.condition = r.text("condition");
  t.system = r.text("system");
  t.number = static_cast<int>(r.integer("number"));
  t.set_number = static_cast<int>(r.integer("set_number"));
  t.recorded = r.integer("recorded") != 0;
  t.state = stored_value<TrialState>(r.text("state"), "trials.state");
  t.redo_of = r.optional_integer("redo_of");
  t.started_at = optional_ns(r, "started_at_ns");
  t.ended_at = optional_ns(r, "ended_at_ns");
  t.outcome_json = r.optional_text("outcome");
  t.session_id = r.optional_integer("session_id");
  return t;
}

}  // namespace

ScheduleRepository::ScheduleRepository(storage::Database& db, StudyRepository& studies) : db_(db), studies_(studies) {
  recover_interrupted();
}

void ScheduleRepository::recover_interrupted() {
  const auto sessions = bulk_move<StudySessionState>(StudySessionEvent::interrupt);
  const auto running = bulk_move<TrialState>(TrialEvent::start).to;
  // Every study session the server left running, and any whose trial it left running.
  std::vector<std::pair<std::int64_t, std::int64_t>> left;  // (study session, study)
  {
    storage::Statement q(db_,
                         "SELECT id, study_id FROM study_sessions WHERE state IN (" + sessions.from +
                             ") OR id IN (SELECT b.study_session_id FROM trials t JOIN blocks b ON b.id = t.block_id "
                             "WHERE t.state = ?) ORDER BY id");
    q.bind(1, name_of(running));
    while (q.step()) {
      const NamedRow r(q);
      left.emplace_back(r.integer("id"), r.integer("study_id"));
    }
  }
  if (left.empty()) return;
  const std::string reason = "the server stopped while it ran";
  storage::Transaction tx(db_);
  for (const auto& [id, study_id] : left) {
    const bool redo = studies_.study_protocol(study_id).redo_interrupted_trials;
    const std::int64_t aborted = abort_running_trials(id, reason, redo, std::nullopt);
    const StudySessionState state = study_session(id).state;
    if (!next_state(state, StudySessionEvent::interrupt)) continue;
    write_state(id, StudySessionEvent::interrupt, *next_state(state, StudySessionEvent::interrupt), reason);
    const std::string what = aborted == 0 ? "it resumes at its next trial"
                             : redo       ? "its running trial was aborted and will be run again when it resumes"
                                          : "its running trial was aborted and it resumes at its next trial (the "
                                            "protocol does not run interrupted trials again)";
    (void)add_note(id, NewNote{"interrupted: the server stopped while this session ran; " + what, std::nullopt});
  }
  tx.commit();
}

StudySession ScheduleRepository::schedule_session(std::int64_t study_id, std::int64_t subject_id) {
  studies_.require_study(study_id, true);
  const Subject subject = studies_.subject(subject_id);
  if (subject.study_id != study_id) {
    throw StudyError(Kind::bad_request, "field 'subject_id' " + std::to_string(subject_id) + " is a subject of study " +
                                            std::to_string(subject.study_id) + ", not " + std::to_string(study_id));
  }
  if (subject.status != RecordStatus::active) {
    throw StudyError(Kind::conflict, "subject " + std::to_string(subject_id) + " is archived");
  }
  const Study study = studies_.study(study_id);
  const Protocol protocol = studies_.study_protocol(study_id);
  storage::Transaction tx(db_);
  {
    std::string open;
    for (const StudySessionState s : all_values<StudySessionState>()) {
      if (!is_over(s)) open += (open.empty() ? "'" : ", '") + std::string(name_of(s)) + "'";
    }
    storage::Statement q(db_, "SELECT id, state FROM study_sessions WHERE subject_id = ? AND state IN (" + open + ")");
    q.bind(1, subject_id);
    if (q.step()) {
      const NamedRow r(q);
      throw StudyError(Kind::conflict, "subject " + std::to_string(subject_id) + " has study session " +
                                           std::to_string(r.integer("id")) + " " + r.text("state") +
                                           " already: finish, abort or cancel it first");
    }
  }
  // How often each row of the square is taken by the study's assignments in force.
  const std::size_t rows = latin_square_rows(protocol.conditions.size());
  std::vector<int> uses(rows, 0);
  {
    storage::Statement q(db_,
                         "SELECT square_row, COUNT(*) AS uses FROM square_assignments WHERE study_id = ? AND "
                         "status = 'active' GROUP BY square_row");
    q.bind(1, study_id);
    while (q.step()) {
      const NamedRow r(q);
      const auto row = static_cast<std::size_t>(r.integer("square_row"));
      if (row < rows) uses[row] = static_cast<int>(r.integer("uses"));
    }
  }
  const std::size_t row = protocol.counterbalance ? least_used_row(protocol.conditions.size(), uses) : 0;
  const SessionPlan plan = plan_session(protocol, row);
  const std::int64_t seed = (study.seed * 1000003 + subject_id) & 0x7fffffff;
  const std::string order = nlohmann::json(plan.order).dump();
  const auto square_row = static_cast<std::int64_t>(plan.square_row);
  {
    storage::Statement a(db_,
                         "INSERT INTO square_assignments(study_id, subject_id, square_row, condition_order) "
                         "VALUES (?, ?, ?, ?)");
    a.bind(1, study_id).bind(2, subject_id).bind(3, square_row).bind(4, std::string_view(order)).run();
  }
  std::int64_t id = 0;
  {
    storage::Statement s(db_,
                         "INSERT INTO study_sessions(study_id, subject_id, square_row, condition_order, seed) "
                         "VALUES (?, ?, ?, ?, ?) RETURNING id");
    s.bind(1, study_id).bind(2, subject_id).bind(3, square_row).bind(4, std::string_view(order)).bind(5, seed);
    if (!s.step()) throw Error("the database did not return the new study session");
    id = NamedRow(s).integer("id");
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
        .bind(3, name_of(b.familiarisation ? BlockKind::familiarisation : BlockKind::condition))
        .bind(4, std::string_view(b.condition))
        .bind(5, std::string_view(b.system))
        .bind(6, std::string_view(b.interface));
    if (!block.step()) throw Error("the database did not return the new block");
    const std::int64_t block_id = NamedRow(block).integer("id");
    block.reset();
    for (const PlannedTrial& t : b.trials) {
      trial.bind(1, block_id)
          .bind(2, static_cast<std::int64_t>(t.number))
          .bind(3, static_cast<std::int64_t>(t.set_number))
          .bind(4, static_cast<std::int64_t>(t.recorded ? 1 : 0))
          .run();
    }
  }
  tx.commit();
  return study_session(id);
}

std::vector<StudySession> ScheduleRepository::study_sessions(std::int64_t study_id) {
  studies_.require_study(study_id, false);
  storage::Statement q(db_, "SELECT id FROM study_sessions WHERE study_id = ? ORDER BY id");
  q.bind(1, study_id);
  std::vector<std::int64_t> ids;
  while (q.step()) ids.push_back(NamedRow(q).integer("id"));
  std::vector<StudySession> list;
  for (const auto id : ids) list.push_back(study_session(id));
  return list;
}

StudySession ScheduleRepository::study_session(std::int64_t id) {
  storage::Statement q(db_,
                       "SELECT id, study_id, subject_id, state, square_row, condition_order, seed, session_id, "
                       "created_at, started_at, ended_at, state_reason FROM study_sessions WHERE id = ?");
  step_to_row(q, id, "study session");
  const NamedRow r(q);
  StudySession s;
  s.id = r.integer("id");
  s.study_id = r.integer("study_id");
  s.subject_id = r.integer("subject_id");
  s.state = stored_value<StudySessionState>(r.text("state"), "study_sessions.state");
  s.square_row = static_cast<int>(r.integer("square_row"));
  s.condition_order = condition_order(r.text("condition_order"));
  s.seed = r.integer("seed");
  s.session_id = r.optional_integer("session_id");
  s.created_at = r.text("created_at");
  s.started_at = r.optional_text("started_at");
  s.ended_at = r.optional_text("ended_at");
  s.state_reason = r.optional_text("state_reason");
  // A stopped run's pause the database has not taken yet: paused, as its console shows it.
  if (const auto it = unwritten_.find(id); it != unwritten_.end()) {
    if (const auto to = next_state(s.state, StudySessionEvent::pause)) {
      s.state = *to;
      s.state_reason = it->second.reason;
    }
  }
  // ?1 redone, ?2 completed. A trial run again in a new row (r) counts once, as its replacement.
  storage::Statement b(db_,
                       "SELECT b.id AS id, b.position AS position, b.kind AS kind, b.condition AS condition, "
                       "b.system AS system, b.interface AS interface, SUM(r.id IS NULL) AS trials, "
                       "SUM(t.state = ?2) AS completed, SUM(t.recorded = 1 AND r.id IS NULL) AS recorded_trials, "
                       "SUM(t.state = ?1) AS redone "
                       "FROM blocks b JOIN trials t ON t.block_id = b.id LEFT JOIN trials r ON r.redo_of = t.id "
                       "WHERE b.study_session_id = ?3 GROUP BY b.id ORDER BY b.position");
  b.bind(1, name_of(TrialState::redone)).bind(2, name_of(TrialState::completed)).bind(3, id);
  while (b.step()) {
    const NamedRow br(b);
    s.blocks.push_back(Block{br.integer("id"), static_cast<int>(br.integer("position")),
                             stored_value<BlockKind>(br.text("kind"), "blocks.kind"), br.text("condition"),
                             br.text("system"), br.text("interface"), static_cast<int>(br.integer("trials")),
                             static_cast<int>(br.integer("completed")), static_cast<int>(br.integer("recorded_trials")),
                             static_cast<int>(br.integer("redone"))});
  }
  return s;
}

void ScheduleRepository::require_study_session(std::int64_t id) {
  storage::Statement q(db_, "SELECT 1 FROM study_sessions WHERE id = ?");
  step_to_row(q, id, "study session");
}

void ScheduleRepository::require_written(std::int64_t id, StudySessionEvent event) {
  const auto it = unwritten_.find(id);
  if (it == unwritten_.end()) return;
  try {
    (void)write_stop(id, it->second);
  } catch (const Error& e) {
    throw StudyError(Kind::unavailable, "study session " + std::to_string(id) + " cannot be written now (" + e.what() +
                                            "): it can " + std::string(name_of(event)) +
                                            " once the database takes writes again");
  }
  unwritten_.erase(it);
}

StudySession ScheduleRepository::change_state(std::int64_t id, StudySessionEvent event) {
  require_written(id, event);
  const StudySessionState to = move(id, study_session(id).state, event);
  if (event == StudySessionEvent::complete) {
    if (const std::int64_t left = trials_to_run(id); left > 0) {
      throw StudyError(Kind::conflict, "study session " + std::to_string(id) + " has " + std::to_string(left) +
                                           " trial" + (left == 1 ? "" : "s") +
                                           " still to run: it cannot complete before every planned trial is done");
    }
  }
  storage::Transaction tx(db_);
  write_state(id, event, to, "");
  if (event == StudySessionEvent::abort) {
    const auto trials = bulk_move<TrialState>(TrialEvent::abort);
    storage::Statement t(db_, "UPDATE trials SET state = ? WHERE state IN (" + trials.from +
                                  ") AND block_id IN (SELECT id FROM blocks WHERE study_session_id = ?)");
    t.bind(1, name_of(trials.to)).bind(2, id).run();
  }
  if (event == StudySessionEvent::cancel) {
    // Never run: its row of the square goes back to the study.
    storage::Statement a(
        db_,
        "UPDATE square_assignments SET status = 'cancelled' WHERE rowid = (SELECT a.rowid FROM "
        "square_assignments a JOIN study_sessions s ON s.study_id = a.study_id AND s.subject_id = "
        "a.subject_id AND s.square_row = a.square_row WHERE s.id = ? AND a.status = 'active' LIMIT 1)");
    a.bind(1, id).run();
  }
  tx.commit();
  return study_session(id);
}

void ScheduleRepository::write_state(std::int64_t id, StudySessionEvent event, StudySessionState to,
                                     const std::string& reason) {
  storage::Statement up(db_, std::string("UPDATE study_sessions SET state = ?, state_reason = ?, ") +
                                 "started_at = CASE WHEN ? THEN " + now_sql + " ELSE started_at END, " +
                                 "ended_at = CASE WHEN ? THEN " + now_sql + " ELSE ended_at END WHERE id = ?");
  up.bind(1, name_of(to));
  bind_or_null(up, 2, reason.empty() ? std::nullopt : std::optional<std::string_view>(reason));
  up.bind(3, std::int64_t{event == StudySessionEvent::start}).bind(4, std::int64_t{is_over(to)}).bind(5, id).run();
}

bool ScheduleRepository::complete_session(std::int64_t study_session_id) {
  if (!next_state(study_session(study_session_id).state, StudySessionEvent::complete)) return true;
  if (trials_to_run(study_session_id) > 0) return false;
  (void)change_state(study_session_id, StudySessionEvent::complete);
  return true;
}

std::int64_t ScheduleRepository::trials_to_run(std::int64_t study_session_id) {
  storage::Statement q(db_,
                       "SELECT COUNT(*) AS n FROM trials t JOIN blocks b ON b.id = t.block_id WHERE "
                       "b.study_session_id = ? AND t.state IN (?, ?)");
  q.bind(1, study_session_id).bind(2, name_of(TrialState::pending)).bind(3, name_of(TrialState::running));
  return q.step() ? NamedRow(q).integer("n") : 0;
}

std::int64_t ScheduleRepository::abort_running_trials(std::int64_t study_session_id, const std::string& reason,
                                                      bool redo, std::optional<nanoseconds> at) {
  const TrialState running = *next_state(TrialState::pending, TrialEvent::start);
  const TrialState aborted = *next_state(running, TrialEvent::abort);
  std::vector<std::int64_t> ids;
  {
    storage::Statement q(db_,
                         "SELECT t.id AS id FROM trials t JOIN blocks b ON b.id = t.block_id WHERE "
                         "b.study_session_id = ? AND t.state = ? ORDER BY t.id");
    q.bind(1, study_session_id).bind(2, name_of(running));
    while (q.step()) ids.push_back(NamedRow(q).integer("id"));
  }
  const std::string outcome = nlohmann::json{{"aborted", reason}}.dump();
  storage::Statement up(db_, "UPDATE trials SET state = ?, ended_at_ns = ?, outcome = ? WHERE id = ?");
  for (const std::int64_t id : ids) {
    up.bind(1, name_of(aborted));
    bind_or_null(up, 2, at ? std::optional<std::int64_t>(at->count()) : std::nullopt);
    up.bind(3, std::string_view(outcome)).bind(4, id).run();
    up.reset();
    if (redo) (void)insert_replacement(id);
  }
  return static_cast<std::int64_t>(ids.size());
}

std::uint64_t ScheduleRepository::stop_run(std::int64_t study_session_id, StoppedRun stop) {
  unwritten_.insert_or_assign(study_session_id, std::move(stop));
  return write_stopped();
}

std::uint64_t ScheduleRepository::write_stopped() {
  std::uint64_t ends = 0;
  for (auto it = unwritten_.begin(); it != unwritten_.end();) {
    try {
      if (write_stop(it->first, it->second)) ++ends;
    } catch (const Error&) {
      ++it;  // the database still refuses: kept for the next try
      continue;
    }
    it = unwritten_.erase(it);
  }
  return ends;
}

bool ScheduleRepository::write_stop(std::int64_t id, const StoppedRun& stop) {
  storage::Transaction tx(db_);
  bool ended = false;
  if (stop.end) {
    try {
      (void)write_trial_end(stop.end->trial_id, *stop.end, stop.at);
      ended = true;
    } catch (const StudyError&) {
      // The trial has moved since (refused before anything was written): its end is not written.
    }
  }
  if (stop.abort_running) (void)abort_running_trials(id, stop.reason, true, stop.at);
  storage::Statement q(db_, "SELECT state FROM study_sessions WHERE id = ?");
  step_to_row(q, id, "study session");
  const auto state = stored_value<StudySessionState>(NamedRow(q).text("state"), "study_sessions.state");
  q.reset();
  if (const auto to = next_state(state, StudySessionEvent::pause)) {
    write_state(id, StudySessionEvent::pause, *to, stop.reason);
    (void)add_note(id, NewNote{"paused: " + stop.reason, std::nullopt});
  }
  tx.commit();
  return ended;
}

void ScheduleRepository::bind_session(std::int64_t study_session_id, std::int64_t session_id) {
  storage::Statement up(db_, "UPDATE study_sessions SET session_id = ? WHERE id = ?");
  up.bind(1, session_id).bind(2, study_session_id).run();
}

Note ScheduleRepository::add_note(std::int64_t study_session_id, const NewNote& note) {
  require_study_session(study_session_id);
  if (note.trial_id) {
    storage::Statement q(db_,
                         "SELECT 1 FROM trials t JOIN blocks b ON b.id = t.block_id WHERE t.id = ? AND "
                         "b.study_session_id = ?");
    q.bind(1, *note.trial_id).bind(2, study_session_id);
    if (!q.step()) {
      throw StudyError(Kind::bad_request, "field 'trial_id' " + std::to_string(*note.trial_id) +
                                              " is not a trial of study session " + std::to_string(study_session_id));
    }
  }
  storage::Statement ins(
      db_, "INSERT INTO notes(study_session_id, trial_id, text) VALUES (?, ?, ?) RETURNING id, written_at");
  ins.bind(1, study_session_id);
  bind_or_null(ins, 2, note.trial_id);
  ins.bind(3, std::string_view(note.text));
  if (!ins.step()) throw Error("the database did not return the new note");
  const NamedRow r(ins);
  return Note{r.integer("id"), study_session_id, note.trial_id, r.text("written_at"), note.text};
}

std::vector<Note> ScheduleRepository::notes(std::int64_t study_session_id) {
  require_study_session(study_session_id);
  storage::Statement q(db_, "SELECT id, trial_id, written_at, text FROM notes WHERE study_session_id = ? ORDER BY id");
  q.bind(1, study_session_id);
  std::vector<Note> list;
  while (q.step()) {
    const NamedRow r(q);
    list.push_back(
        Note{r.integer("id"), study_session_id, r.optional_integer("trial_id"), r.text("written_at"), r.text("text")});
  }
  return list;
}

Trial ScheduleRepository::trial(std::int64_t id) {
  storage::Statement q(db_, std::string("SELECT ") + trial_columns +
                                ", (SELECT r.id FROM trials r WHERE r.redo_of = t.id) AS redone_by "
                                "FROM trials t JOIN blocks b ON b.id = t.block_id WHERE t.id = ?");
  step_to_row(q, id, "trial");
  const NamedRow r(q);
  Trial t = trial_row(r);
  t.redone_by = r.optional_integer("redone_by");
  return t;
}

std::vector<StudyTrial> ScheduleRepository::study_trials(std::int64_t study_id) {
  studies_.require_study(study_id, false);
  storage::Statement q(db_, std::string("SELECT ") + trial_columns +
                                ", ss.subject_id AS subject_id, su.code AS subject_code, ss.state AS session_state "
                                "FROM trials t JOIN blocks b ON b.id = t.block_id "
                                "JOIN study_sessions ss ON ss.id = b.study_session_id "
                                "JOIN subjects su ON su.id = ss.subject_id "
                                "WHERE ss.study_id = ? ORDER BY ss.id, b.position, t.number, t.id");
  q.bind(1, study_id);
  std::vector<StudyTrial> list;
  std::unordered_map<std::int64_t, std::size_t> at;  // trial id → its place in the list
  while (q.step()) {
    const NamedRow r(q);
    list.push_back(StudyTrial{trial_row(r), r.integer("subject_id"), r.text("subject_code"),
                              static_cast<int>(r.integer("block_position")),
                              stored_value<BlockKind>(r.text("block_kind"), "blocks.kind"), r.text("interface"),
                              stored_value<StudySessionState>(r.text("session_state"), "study_sessions.state")});
    at.emplace(list.back().trial.id, list.size() - 1);
  }
  // A replacement is in its old trial's block, so in this list too.
  for (const StudyTrial& t : list) {
    if (!t.trial.redo_of) continue;
    if (const auto old = at.find(*t.trial.redo_of); old != at.end()) list[old->second].trial.redone_by = t.trial.id;
  }
  return list;
}

RunPlan ScheduleRepository::run_plan(std::int64_t study_session_id) {
  const StudySession session = study_session(study_session_id);
  RunPlan plan{studies_.study_protocol(session.study_id), {}};
  storage::Statement t(db_,
                       "SELECT id, number, set_number, recorded FROM trials WHERE block_id = ? AND state = ? "
                       "ORDER BY number, id");
  for (const Block& b : session.blocks) {
    RunnerBlock block;
    block.id = b.id;
    block.condition = b.condition;
    block.system = b.system;
    const BlockShape* shape = nullptr;
    if (b.kind == BlockKind::familiarisation) {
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
    t.bind(1, b.id).bind(2, name_of(TrialState::pending));
    while (t.step()) {
      const NamedRow r(t);
      block.trials.push_back({r.integer("id"), static_cast<int>(r.integer("number")),
                              static_cast<int>(r.integer("set_number")), r.integer("recorded") != 0});
    }
    t.reset();
    plan.blocks.push_back(std::move(block));
  }
  return plan;
}

TrialState ScheduleRepository::trial_state(std::int64_t trial_id) {
  storage::Statement q(db_, "SELECT state FROM trials WHERE id = ?");
  step_to_row(q, trial_id, "trial");
  return stored_value<TrialState>(NamedRow(q).text("state"), "trials.state");
}

std::int64_t ScheduleRepository::insert_replacement(std::int64_t trial_id) {
  storage::Statement again(db_,
                           "INSERT INTO trials(block_id, number, set_number, recorded, redo_of) SELECT block_id, "
                           "number, set_number, recorded, id FROM trials WHERE id = ? RETURNING id");
  again.bind(1, trial_id);
  if (!again.step()) throw Error("the database did not return the new trial");
  const std::int64_t id = NamedRow(again).integer("id");
  again.reset();
  return id;
}

void ScheduleRepository::trial_started(std::int64_t trial_id, nanoseconds at) {
  const TrialState to = move(trial_id, trial_state(trial_id), TrialEvent::start);
  storage::Statement up(db_,
                        "UPDATE trials SET state = ?, started_at_ns = ?, session_id = (SELECT ss.session_id FROM "
                        "blocks b JOIN study_sessions ss ON ss.id = b.study_session_id WHERE b.id = trials.block_id) "
                        "WHERE id = ?");
  up.bind(1, name_of(to)).bind(2, static_cast<std::int64_t>(at.count())).bind(3, trial_id).run();
}

std::optional<std::int64_t> ScheduleRepository::trial_ended(std::int64_t trial_id, const RunnerActions::Ended& end,
                                                            nanoseconds at) {
  storage::Transaction tx(db_);
  const auto replacement = write_trial_end(trial_id, end, at);
  tx.commit();
  return replacement;
}

std::optional<std::int64_t> ScheduleRepository::write_trial_end(std::int64_t trial_id, const RunnerActions::Ended& end,
                                                                nanoseconds at) {
  const TrialState to = move(trial_id, trial_state(trial_id), end.event());
  storage::Statement up(db_, "UPDATE trials SET state = ?, ended_at_ns = ?, outcome = ? WHERE id = ?");
  up.bind(1, name_of(to))
      .bind(2, static_cast<std::int64_t>(at.count()))
      .bind(3, std::string_view(end.outcome_json))
      .bind(4, trial_id)
      .run();
  if (end.redo) return insert_replacement(trial_id);
  return std::nullopt;
}

RedoResult ScheduleRepository::redo_trial(std::int64_t trial_id, const std::function<void(const Redo&)>& check) {
  const Trial old = trial(trial_id);
  const StudySessionState session_state = study_session(old.study_session_id).state;
  if (const auto why = redo_refusal(trial_id, old.state, old.redone_by, old.study_session_id, session_state)) {
    throw StudyError(Kind::conflict, *why);
  }
  const TrialState to = move(trial_id, old.state, TrialEvent::redo);
  storage::Transaction tx(db_);
  const std::int64_t new_id = insert_replacement(trial_id);
  check(Redo{old.study_session_id, old.block_id, RunnerTrial{new_id, old.number, old.set_number, old.recorded}});
  // (A refusal rolls the new row back with the transaction.)
  storage::Statement mark(db_, "UPDATE trials SET state = ? WHERE id = ?");
  mark.bind(1, name_of(to)).bind(2, trial_id).run();
  tx.commit();
  return RedoResult{trial(new_id), trial(trial_id)};
}

}  // namespace leadtime::server::experiments
