#include "server/http/study_json.hpp"

#include <gtest/gtest.h>

#include <set>

#include "server/experiments/study_error.hpp"
#include "tests/support/study_refusal.hpp"

namespace leadtime::server {
namespace {

using experiments::StudyError;
using nlohmann::json;
namespace ex = experiments;

std::vector<ex::Protocol> templates() {
  return ex::load_protocol_directory(LEADTIME_PROTOCOLS_DIR);
}

// The 400 a body gets.
template <typename F>
std::string bad_request_of(F&& f) {
  return ex::study_refusal_of(f, StudyError::Kind::bad_request);
}

// The date a body is checked on.
constexpr std::chrono::sys_days json_today{std::chrono::year{2026} / std::chrono::December / 24};

std::set<std::string> keys(const json& j) {
  std::set<std::string> k;
  for (const auto& [key, value] : j.items()) k.insert(key);
  return k;
}

TEST(StudyJson, ANewStudyNamesEachBadField) {
  const auto t = templates();
  const auto refusal = [&](const std::string& body) {
    return bad_request_of([&] { (void)new_study_from(json::parse(body), t); });
  };
  EXPECT_EQ(refusal("{}"), "field 'name' is required (a string)");
  EXPECT_EQ(refusal(R"({"name": " "})"), "field 'name' must not be blank");
  EXPECT_EQ(refusal(R"({"name": "x"})"),
            "field 'protocol' name a protocol template (GET /api/protocols) or give a \"protocol_definition\", one of "
            "the two");
  EXPECT_EQ(refusal(R"({"name": "x", "protocol": "experiment-9"})"),
            "field 'protocol' 'experiment-9' is not a protocol template (GET /api/protocols)");
  EXPECT_EQ(refusal(R"({"name": "x", "protocol": "experiment-3", "seed": -1})"),
            "field 'seed' must be a whole number from 0 to 2147483647");
  EXPECT_EQ(refusal(R"({"name": "x", "protocol": "experiment-3", "extra": 1})"), "unknown field 'extra'");
  EXPECT_EQ(refusal("[]"), "expected a JSON object");
  EXPECT_EQ(refusal(R"({"name": "x", "protocol_definition": {"format": "leadtime-protocol 1", "name": "x", )"
                    R"("task": "catching", "conditions": [{"system": "Q"}]}})"),
            "field 'protocol_definition': conditions[0]: field 'system' \"Q\" is not a catching system (A, B, C, D, "
            "automatic)");
  const ex::NewStudy s = new_study_from(json::parse(R"({"name": "Exp 3", "protocol": "experiment-3", "seed": 9})"), t);
  EXPECT_EQ(s.name, "Exp 3");
  EXPECT_EQ(s.protocol.name, "experiment-3");
  EXPECT_EQ(s.seed, 9);
  // Without a seed, one of 31 bits.
  const ex::NewStudy unseeded = new_study_from(json::parse(R"({"name": "y", "protocol": "experiment-4"})"), t);
  EXPECT_GE(unseeded.seed, 0);
  EXPECT_LE(unseeded.seed, 2147483647);
}

TEST(StudyJson, ASubjectsFieldsAreCheckedOneByOne) {
  const auto refusal = [](const std::string& body, bool creating = true) {
    return bad_request_of([&] { (void)subject_request_from(json::parse(body), creating, json_today); });
  };
  EXPECT_EQ(refusal("{}"), "field 'code' is required (a string)");
  EXPECT_EQ(refusal(R"({"code": "Jane Doe"})"),
            "field 'code' must be 1–32 letters, digits, '-' or '_' (a pseudonym, not a name)");
  EXPECT_EQ(refusal(R"({"code": 7})"), "field 'code' must be a string");
  EXPECT_EQ(refusal(R"({"code": "S9", "age": 3})"), "field 'age' must be a whole number from 5 to 120");
  EXPECT_EQ(refusal(R"({"code": "S9", "sex": "f"})"),
            "field 'sex' must be one of \"female\", \"male\", \"other\", \"undisclosed\"");
  EXPECT_EQ(refusal(R"({"code": "S9", "handedness": "x"})"),
            "field 'handedness' must be one of \"right\", \"left\", \"ambidextrous\"");
  EXPECT_EQ(refusal(R"({"code": "S9", "familiarity": {"ball_sports": 5}})"),
            "familiarity: field 'ball_sports' must be a whole number from 0 to 4");
  EXPECT_EQ(refusal(R"({"code": "S9", "familiarity": 3})"), "field 'familiarity' must be an object");
  EXPECT_EQ(refusal(R"({"code": "S9", "stereo": {"eye_separation_mm": 500}})"),
            "stereo: field 'eye_separation_mm' must be a number from 10 to 100");
  EXPECT_EQ(refusal(R"({"code": "S9", "stereo": {"mode": "holo"}})"),
            "stereo: field 'mode' must be one of \"mono\", \"anaglyph\", \"side-by-side\", \"cross-eyed\", "
            "\"top-bottom\", \"xr\"");
  EXPECT_EQ(refusal(R"({"code": "S9", "identity": {"ssn": "1"}})"), "identity: unknown field 'ssn'");
  // The consent date is a date, a real one, not after the server's date (and a day), when created or changed.
  for (const bool creating : {true, false}) {
    const std::string code = creating ? R"("code": "S9", )" : "";
    const auto consent = [&](const std::string& date) {
      return refusal("{" + code + R"("identity": {"consent_given_at": ")" + date + R"("}})", creating);
    };
    EXPECT_EQ(consent("yesterday"),
              "identity: field 'consent_given_at' must be a date as YYYY-MM-DD, e.g. 2026-12-24 (not \"yesterday\")");
    EXPECT_EQ(consent("2026-02-30"), "identity: field 'consent_given_at' is not a calendar date: 2026-02 has 28 days");
    EXPECT_EQ(consent("2026-12-31"),
              "identity: field 'consent_given_at' is in the future: 2026-12-31 is after the server's date, 2026-12-24 "
              "(UTC), by more than a day");
    EXPECT_EQ(refusal("{" + code + R"("identity": {"full_name": " "}})", creating),
              "identity: field 'full_name' must not be blank");
  }
  EXPECT_EQ(refusal(R"({"code": "S9", "nick": "x"})"), "unknown field 'nick'");
  EXPECT_EQ(refusal(R"({"code": "S2"})", false), "field 'code' cannot change: it names the subject in every record");
  EXPECT_EQ(refusal("null"), "expected a JSON object");

  const SubjectRequest r =
      subject_request_from(json::parse(R"({"code": "S01", "age": 27, "sex": "other", "handedness": "ambidextrous",
                      "familiarity": {"video_games": 4}, "stereo": {"zero_parallax_m": 3, "mode": "cross-eyed"},
                      "identity": {"contact": "c@example.org"}})"),
                           true, json_today);
  EXPECT_EQ(r.code, "S01");
  EXPECT_EQ(r.fields.answers.age, 27);
  EXPECT_EQ(r.fields.answers.sex, ex::Sex::other);
  EXPECT_EQ(r.fields.answers.handedness, ex::Handedness::ambidextrous);
  EXPECT_EQ(r.fields.answers.familiarity.video_games, 4);
  EXPECT_FALSE(r.fields.answers.familiarity.ball_sports.has_value());
  EXPECT_DOUBLE_EQ(*r.fields.answers.stereo.zero_parallax_m, 3.0);
  EXPECT_EQ(r.fields.answers.stereo.mode, ex::StereoMode::cross_eyed);
  ASSERT_TRUE(r.fields.identity.has_value());
  EXPECT_EQ(r.fields.identity->contact, "c@example.org");
  EXPECT_FALSE(r.fields.identity->full_name.has_value());
  // An empty identity is an identity given (its row is made), none is not.
  EXPECT_TRUE(
      subject_request_from(json::parse(R"({"code": "S02", "identity": {}})"), true, json_today).fields.identity);
  EXPECT_EQ(subject_request_from(json::parse(R"({"identity": {"consent_given_at": "2024-02-29"}})"), false, json_today)
                .fields.identity->consent_given_at,
            "2024-02-29");
  EXPECT_FALSE(subject_request_from(json::parse(R"({"age": 30})"), false, json_today).fields.identity);
}

TEST(StudyJson, SchedulesNotesAndStartsNameTheirFields) {
  EXPECT_EQ(bad_request_of([] { (void)subject_id_from(json::object()); }),
            "field 'subject_id' is required (a whole number)");
  EXPECT_EQ(bad_request_of([] {
              (void)subject_id_from(json{{"subject_id", "S01"}});
            }),
            "field 'subject_id' must be a whole number from 1 to 9223372036854775807");
  EXPECT_EQ(bad_request_of([] { (void)subject_id_from(json{{"subject_id", 1}, {"x", 1}}); }), "unknown field 'x'");
  EXPECT_EQ(subject_id_from(json{{"subject_id", 12}}), 12);
  EXPECT_EQ(bad_request_of([] { (void)note_from(json::object()); }), "field 'text' is required (a string)");
  EXPECT_EQ(bad_request_of([] { (void)note_from(json{{"text", " \t\r\n"}}); }), "field 'text' must not be blank");
  EXPECT_EQ(bad_request_of([] {
              (void)note_from(json{{"text", "x"}, {"trial_id", 0}});
            }),
            "field 'trial_id' must be a whole number from 1 to 9223372036854775807");
  const ex::NewNote n = note_from(json{{"text", "chair"}, {"trial_id", 4}});
  EXPECT_EQ(n.text, "chair");
  EXPECT_EQ(n.trial_id, 4);
  EXPECT_FALSE(note_from(json{{"text", "x"}}).trial_id.has_value());
  EXPECT_EQ(bad_request_of([] {
              (void)session_id_from(json{{"session_id", "x"}});
            }),
            "field 'session_id' must be a whole number from 1 to 9223372036854775807");
  EXPECT_EQ(session_id_from(json::object()), std::nullopt);
  EXPECT_EQ(session_id_from(json{{"session_id", 3}}), 3);
}

TEST(StudyJson, EachViewHasTheFieldsTheApiHasAlwaysSent) {
  ex::Study study{2, "pilot", "pilot", R"({"name":"pilot"})", 3, ex::RecordStatus::archived, "2026-01-01T00:00:00.000Z",
                  4};
  const json sj = study_json(study);
  EXPECT_EQ(keys(sj), (std::set<std::string>{"id", "name", "protocol_name", "protocol", "seed", "status", "created_at",
                                             "subjects"}));
  EXPECT_EQ(sj["protocol"]["name"], "pilot");
  EXPECT_EQ(sj["status"], "archived");
  EXPECT_EQ(studies_json({study, study})["studies"].size(), 2u);

  ex::Subject subject;
  subject.id = 1;
  subject.code = "S01";
  subject.answers.sex = ex::Sex::undisclosed;
  subject.answers.stereo.mode = ex::StereoMode::top_bottom;
  json one = subject_json(subject);
  EXPECT_EQ(keys(one), (std::set<std::string>{"id", "study_id", "code", "age", "sex", "handedness", "familiarity",
                                              "stereo", "status", "created_at"}));
  EXPECT_TRUE(one["age"].is_null());
  EXPECT_EQ(one["sex"], "undisclosed");
  EXPECT_EQ(one["stereo"]["mode"], "top-bottom");
  EXPECT_TRUE(one["stereo"]["eye_separation_mm"].is_null());
  EXPECT_EQ(keys(one["familiarity"]), (std::set<std::string>{"ball_sports", "video_games", "rc_models"}));
  subject.consent_recorded = false;
  EXPECT_EQ(subject_json(subject)["consent_recorded"], false);
  EXPECT_EQ(keys(identity_json(1, {})),
            (std::set<std::string>{"subject_id", "full_name", "contact", "consent_given_at", "consent_document"}));
  const json history = identity_history_json(
      1, {ex::IdentityChange{3, "2026-12-24T17:00:00.000Z", "experimenter", "full_name", std::nullopt, "Ada"},
          ex::IdentityChange{4, "2026-12-24T17:05:00.000Z", "experimenter", "full_name", "Ada", "Ada L."}});
  EXPECT_EQ(keys(history), (std::set<std::string>{"subject_id", "changes"}));
  ASSERT_EQ(history["changes"].size(), 2u);
  EXPECT_EQ(keys(history["changes"][0]),
            (std::set<std::string>{"id", "changed_at", "changed_by", "field", "old_value", "new_value"}));
  EXPECT_TRUE(history["changes"][0]["old_value"].is_null());
  EXPECT_EQ(history["changes"][1]["old_value"], "Ada");
  EXPECT_EQ(history["changes"][1]["new_value"], "Ada L.");

  ex::StudySession s;
  s.id = 5;
  s.condition_order = {"A", "C"};
  s.blocks = {ex::Block{1, 0, ex::BlockKind::familiarisation, "A", "A", "display", 20, 3, 0, 1},
              ex::Block{2, 1, ex::BlockKind::condition, "C", "C", "display", 48, 0, 36, 0}};
  const json sess = study_session_json(s);
  EXPECT_EQ(keys(sess), (std::set<std::string>{"id", "study_id", "subject_id", "state", "square_row", "condition_order",
                                               "seed", "session_id", "created_at", "started_at", "ended_at",
                                               "state_reason", "blocks", "progress"}));
  EXPECT_EQ(sess["state"], "scheduled");
  EXPECT_EQ(sess["condition_order"], json::array({"A", "C"}));
  EXPECT_EQ(sess["progress"], (json{{"trials", 68}, {"completed", 3}}));
  EXPECT_EQ(keys(sess["blocks"][0]),
            (std::set<std::string>{"id", "position", "kind", "condition", "system", "interface", "trials", "completed",
                                   "recorded_trials", "redone"}));
  EXPECT_EQ(sess["blocks"][0]["kind"], "familiarisation");

  const ex::Note note{3, 5, 9, "2026-01-01T00:00:00.000Z", "chair"};
  EXPECT_EQ(keys(note_json(note)), (std::set<std::string>{"id", "study_session_id", "trial_id", "written_at", "text"}));
  EXPECT_EQ(keys(notes_json({note})["notes"][0]), (std::set<std::string>{"id", "trial_id", "written_at", "text"}));

  ex::Trial t;
  t.id = 8;
  t.state = ex::TrialState::completed;
  t.started_at = std::chrono::nanoseconds(1'000'000'000);
  t.ended_at = std::chrono::nanoseconds(3'500'000'000);
  t.outcome_json = R"({"caught":true,"closest_m":0.0000})";
  t.redone_by = 11;
  const json tj = trial_json(t);
  EXPECT_EQ(keys(tj), (std::set<std::string>{"id", "study_session_id", "block_id", "condition", "system", "number",
                                             "set_number", "recorded", "state", "redo_of", "started_at_ns",
                                             "ended_at_ns", "outcome", "redone_by", "session_id"}));
  EXPECT_EQ(tj["ended_at_ns"].get<std::int64_t>() - tj["started_at_ns"].get<std::int64_t>(), 2'500'000'000);
  EXPECT_EQ(tj["outcome"]["caught"], true);
  EXPECT_EQ(tj["redone_by"], 11);
  EXPECT_TRUE(tj["session_id"].is_null());
  EXPECT_EQ(keys(redo_json({t, t})), (std::set<std::string>{"trial", "redone"}));

  // The trial table: its subject and block, no redone_by; an outcome that is not an object shows as none.
  ex::StudyTrial row{t, 4, "P01", 1, ex::BlockKind::condition, "xr"};
  ex::StudyTrial broken = row;
  broken.trial.outcome_json = "not json";
  ex::StudyTrial listed = row;
  listed.trial.outcome_json = "[1, 2]";
  const json table = study_trials_json({row, broken, listed});
  EXPECT_EQ(keys(table["trials"][0]), (std::set<std::string>{"id",           "study_session_id",
                                                             "subject_id",   "subject_code",
                                                             "block_id",     "block_position",
                                                             "block_kind",   "condition",
                                                             "system",       "interface",
                                                             "number",       "set_number",
                                                             "recorded",     "state",
                                                             "redo_of",      "started_at_ns",
                                                             "ended_at_ns",  "outcome",
                                                             "redo_allowed", "redo_refusal"}));
  EXPECT_EQ(table["trials"][0]["outcome"]["closest_m"], 0.0);
  // Whether the redo would take it: the schedule's rule, then the runner's.
  EXPECT_EQ(table["trials"][0]["redo_allowed"], false);
  EXPECT_EQ(table["trials"][0]["redo_refusal"], "trial 8 is run again already, as trial 11");
  ex::StudyTrial open = row;
  open.trial.redone_by.reset();
  open.session_state = ex::StudySessionState::paused;
  EXPECT_EQ(study_trials_json({open})["trials"][0]["redo_allowed"], true);
  EXPECT_TRUE(study_trials_json({open})["trials"][0]["redo_refusal"].is_null());
  const json refused =
      study_trials_json({open}, [](const ex::StudyTrial&) { return std::optional<std::string>("not now"); });
  EXPECT_EQ(refused["trials"][0]["redo_allowed"], false);
  EXPECT_EQ(refused["trials"][0]["redo_refusal"], "not now");
  EXPECT_TRUE(table["trials"][1]["outcome"].is_null());
  EXPECT_TRUE(table["trials"][2]["outcome"].is_null());
  EXPECT_EQ(table["trials"][0]["interface"], "xr");

  const json p = protocols_json(templates());
  ASSERT_EQ(p["protocols"].size(), 5u);
  for (const json& each : p["protocols"]) {
    if (each["name"] == "experiment-3") {
      EXPECT_EQ(each["trials_per_subject"], 164);
      EXPECT_EQ(each["recorded_trials_per_subject"], 108);
    }
  }
}

}  // namespace
}  // namespace leadtime::server
