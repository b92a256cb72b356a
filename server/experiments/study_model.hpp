#pragma once

// The study data as the server works with it (migrations/0004_experiments.sql,
// 0005_schedule.sql, 0008_trial_sessions.sql): a study runs one protocol; its
// subjects are pseudonymous codes with the answers the analyses use, who they
// are kept apart; a study session is one subject's run of the protocol, cut
// into blocks (one per condition) of trials, with the experimenter's notes.
// The repositories (study_repository.hpp, schedule_repository.hpp) read and
// write these; the HTTP API's JSON is made from them at its boundary
// (server/http/study_json.hpp).
//
// Times written by SQLite (created_at, started_at, …) are its ISO 8601 UTC
// text; a trial's times are on the server's clock.

#include <array>
#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "server/experiments/enum_names.hpp"
#include "server/experiments/protocol.hpp"
#include "server/experiments/study_states.hpp"

namespace leadtime::server::experiments {

// A study or a subject: kept for good once it has data, archived instead of deleted.
enum class RecordStatus : std::uint8_t { active, archived };
enum class Sex : std::uint8_t { female, male, other, undisclosed };
enum class Handedness : std::uint8_t { right, left, ambidextrous };
enum class BlockKind : std::uint8_t { familiarisation, condition };
// The console's stereo modes (web/src/stereo_settings.js), and xr in a headset.
enum class StereoMode : std::uint8_t { mono, anaglyph, side_by_side, cross_eyed, top_bottom, xr };

template <>
struct EnumNames<RecordStatus> {
  static constexpr std::array<std::string_view, 2> names{"active", "archived"};
};
template <>
struct EnumNames<Sex> {
  static constexpr std::array<std::string_view, 4> names{"female", "male", "other", "undisclosed"};
};
template <>
struct EnumNames<Handedness> {
  static constexpr std::array<std::string_view, 3> names{"right", "left", "ambidextrous"};
};
template <>
struct EnumNames<BlockKind> {
  static constexpr std::array<std::string_view, 2> names{"familiarisation", "condition"};
};
template <>
struct EnumNames<StereoMode> {
  static constexpr std::array<std::string_view, 6> names{"mono",       "anaglyph",   "side-by-side",
                                                         "cross-eyed", "top-bottom", "xr"};
};

struct Study {
  std::int64_t id = 0;
  std::string name;
  std::string protocol_name;
  std::string protocol_json;  // the protocol as it was when the study was made (protocol_json())
  std::int64_t seed = 0;      // for every random choice the scheduler makes
  RecordStatus status = RecordStatus::active;
  std::string created_at;
  std::int64_t subjects = 0;  // how many it has
};

struct NewStudy {
  std::string name;
  Protocol protocol;
  std::int64_t seed = 0;
};

// Each answer is unset until given. Familiarity: 0 (none) to 4 (very familiar).
struct Familiarity {
  std::optional<int> ball_sports, video_games, rc_models;
};
// The subject's own settings of the console's stereo panel.
struct StereoSettings {
  std::optional<double> eye_separation_mm, zero_parallax_m, screen_width_m;
  std::optional<StereoMode> mode;
};
struct SubjectAnswers {
  std::optional<int> age;
  std::optional<Sex> sex;
  std::optional<Handedness> handedness;
  Familiarity familiarity;
  StereoSettings stereo;
};

// Who a subject is and their consent: in a table of its own that no listing or export reads.
struct SubjectIdentity {
  std::optional<std::string> full_name, contact;
  std::optional<std::string> consent_given_at;  // ISO 8601, when the subject signed
  std::optional<std::string> consent_document;  // which form, e.g. its version
};

// One field of an identity changed (migrations/0013_identity_history.sql):
// registering a subject changes each field it gives from unset.
struct IdentityChange {
  std::int64_t id = 0;
  std::string changed_at;                // SQLite's UTC text
  std::string changed_by;                // the role of the token that changed it: "experimenter"
  std::string field;                     // "full_name", "contact", "consent_given_at" or "consent_document"
  std::optional<std::string> old_value;  // unset: not given before
  std::string new_value;
};

struct Subject {
  std::int64_t id = 0;
  std::int64_t study_id = 0;
  std::string code;  // a pseudonym, never a name
  SubjectAnswers answers;
  RecordStatus status = RecordStatus::active;
  std::string created_at;
  // Read with one subject (not in a study's listing): whether its identity holds a consent time.
  std::optional<bool> consent_recorded;
};

// What a new subject gives, or an update changes: the answers given (those
// left unset stay as they are), and the identity when it is given at all.
struct SubjectFields {
  SubjectAnswers answers;
  std::optional<SubjectIdentity> identity;
};

// A block of a study session with its trials' progress.
struct Block {
  std::int64_t id = 0;
  int position = 0;  // 0, 1, … in the order run
  BlockKind kind = BlockKind::condition;
  std::string condition;  // its label: system, or system/interface
  std::string system;
  std::string interface;
  int trials = 0;  // its trials, the redone ones left out
  int completed = 0;
  int recorded_trials = 0;  // of its trials, those recorded
  int redone = 0;
};

struct StudySession {
  std::int64_t id = 0;
  std::int64_t study_id = 0;
  std::int64_t subject_id = 0;
  StudySessionState state = StudySessionState::scheduled;
  int square_row = 0;                        // its row of the balanced Latin square
  std::vector<std::string> condition_order;  // condition labels, in the order run
  std::int64_t seed = 0;
  std::optional<std::int64_t> session_id;  // the teleoperation session it runs or ran in, latest
  std::string created_at;
  std::optional<std::string> started_at, ended_at;
  // Why the server moved it to its state (a stopped run's pause, an
  // interrupted one); empty after the experimenter's own moves.
  std::optional<std::string> state_reason;
  std::vector<Block> blocks;  // in the order run

  struct Progress {
    int trials = 0;
    int completed = 0;
  };
  [[nodiscard]] Progress progress() const noexcept {
    Progress p;
    for (const Block& b : blocks) {
      p.trials += b.trials;
      p.completed += b.completed;
    }
    return p;
  }
};

// One trial, with its block's condition and system.
struct Trial {
  std::int64_t id = 0;
  std::int64_t study_session_id = 0;
  std::int64_t block_id = 0;
  std::string condition;
  std::string system;
  int number = 0;      // 1, 2, … within its block
  int set_number = 0;  // 0: practice; 1, 2, …: the recorded sets
  bool recorded = false;
  TrialState state = TrialState::pending;
  std::optional<std::int64_t> redo_of;                           // the trial this one replaces
  std::optional<std::int64_t> redone_by;                         // the trial that replaces this one
  std::optional<std::chrono::nanoseconds> started_at, ended_at;  // server clock
  std::optional<std::string> outcome_json;                       // as the runner wrote it
  std::optional<std::int64_t> session_id;                        // the teleoperation session it ran in
};

// A trial as a study's trial table lists it: with its subject and its block.
struct StudyTrial {
  Trial trial;
  std::int64_t subject_id = 0;
  std::string subject_code;
  int block_position = 0;
  BlockKind block_kind = BlockKind::condition;
  std::string interface;
  StudySessionState session_state = StudySessionState::scheduled;  // of its study session
};

struct Note {
  std::int64_t id = 0;
  std::int64_t study_session_id = 0;
  std::optional<std::int64_t> trial_id;  // the trial it is about, if one
  std::string written_at;
  std::string text;
};

struct NewNote {
  std::string text;
  std::optional<std::int64_t> trial_id;
};

}  // namespace leadtime::server::experiments
