#include "server/http/study_json.hpp"

#include <algorithm>
#include <limits>
#include <random>

#include "server/config/json_fields.hpp"
#include "server/experiments/consent.hpp"
#include "server/experiments/study_error.hpp"
#include "shared/core/error.hpp"

namespace leadtime::server {
namespace {

using experiments::StudyError;
using nlohmann::json;
namespace ex = experiments;

constexpr long long max_id = std::numeric_limits<std::int64_t>::max();

// Reads a body's fields, turning a JsonFields fault into a 400.
template <typename F>
auto checked(F&& f) {
  try {
    return f();
  } catch (const Error& e) {
    throw StudyError(StudyError::Kind::bad_request, e.what());
  }
}

bool is_blank(const std::string& s, const char* blanks) {
  return s.find_first_not_of(blanks) == std::string::npos;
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

// The field as one of an enum's names.
template <typename E>
std::optional<E> one_of(JsonFields& f, const char* key) {
  const auto v = f.text(key, 32);
  if (!v) return std::nullopt;
  if (const auto value = ex::from_name<E>(*v)) return value;
  f.fail(key, "must be one of " + ex::quoted_names<E>());
}

std::optional<int> small_integer(JsonFields& f, const char* key, int lo, int hi) {
  const auto v = f.integer(key, lo, hi);
  return v ? std::optional(static_cast<int>(*v)) : std::nullopt;
}

template <typename T>
json nullable(const std::optional<T>& v) {
  return v ? json(*v) : json(nullptr);
}
json nullable(const std::optional<std::chrono::nanoseconds>& v) {
  return v ? json(v->count()) : json(nullptr);
}

}  // namespace

ex::NewStudy new_study_from(const json& body, const std::vector<ex::Protocol>& templates) {
  return checked([&] {
    ex::NewStudy study;
    JsonFields f(body, "");
    study.name = f.required_text("name", 200);
    if (is_blank(study.name, " \t")) f.fail("name", "must not be blank");
    const auto template_name = f.text("protocol", 64);
    const json* definition = f.object("protocol_definition");
    if (template_name.has_value() == (definition != nullptr)) {
      f.fail("protocol",
             "name a protocol template (GET /api/protocols) or give a \"protocol_definition\", one of the two");
    }
    if (template_name) {
      const auto it = std::find_if(templates.begin(), templates.end(),
                                   [&](const ex::Protocol& p) { return p.name == *template_name; });
      if (it == templates.end())
        f.fail("protocol", "'" + *template_name + "' is not a protocol template (GET /api/protocols)");
      study.protocol = *it;
    } else {
      study.protocol = ex::parse_protocol(definition->dump(), "field 'protocol_definition'");
    }
    study.seed = f.integer("seed", 0, 2147483647).value_or(static_cast<long long>(std::random_device{}() & 0x7fffffff));
    f.finish();
    return study;
  });
}

SubjectRequest subject_request_from(const json& body, bool creating, std::chrono::sys_days today) {
  return checked([&] {
    SubjectRequest request;
    JsonFields f(body, "");
    if (creating) {
      request.code = f.required_text("code", 32);
      if (!is_code(request.code)) f.fail("code", "must be 1–32 letters, digits, '-' or '_' (a pseudonym, not a name)");
    } else if (f.any("code") != nullptr) {
      f.fail("code", "cannot change: it names the subject in every record");
    }
    ex::SubjectAnswers& a = request.fields.answers;
    a.age = small_integer(f, "age", 5, 120);
    a.sex = one_of<ex::Sex>(f, "sex");
    a.handedness = one_of<ex::Handedness>(f, "handedness");
    if (const json* fam = f.object("familiarity")) {
      JsonFields g(*fam, "familiarity: ");
      a.familiarity = {small_integer(g, "ball_sports", 0, 4), small_integer(g, "video_games", 0, 4),
                       small_integer(g, "rc_models", 0, 4)};
      g.finish();
    }
    if (const json* st = f.object("stereo")) {
      JsonFields g(*st, "stereo: ");
      // The console's stereo panel takes the same ranges (web/src/stereo_settings.js).
      a.stereo.eye_separation_mm = g.number("eye_separation_mm", 10.0, 100.0);
      a.stereo.zero_parallax_m = g.number("zero_parallax_m", 0.2, 50.0);
      a.stereo.screen_width_m = g.number("screen_width_m", 0.05, 20.0);
      a.stereo.mode = one_of<ex::StereoMode>(g, "mode");
      g.finish();
    }
    if (const json* who = f.object("identity")) {
      JsonFields g(*who, "identity: ");
      request.fields.identity = ex::SubjectIdentity{g.text("full_name", 200), g.text("contact", 200),
                                                    g.text("consent_given_at", 40), g.text("consent_document", 200)};
      g.finish();
      const ex::SubjectIdentity& given = *request.fields.identity;
      if (given.full_name && is_blank(*given.full_name, " \t")) g.fail("full_name", "must not be blank");
      if (given.consent_given_at) {
        if (const auto why = ex::consent_date_refusal(*given.consent_given_at, today)) g.fail("consent_given_at", *why);
      }
    }
    f.finish();
    return request;
  });
}

std::int64_t subject_id_from(const json& body) {
  return checked([&] {
    JsonFields f(body, "");
    const auto id = f.required_integer("subject_id", 1, max_id);
    f.finish();
    return static_cast<std::int64_t>(id);
  });
}

ex::NewNote note_from(const json& body) {
  return checked([&] {
    ex::NewNote note;
    JsonFields f(body, "");
    note.text = f.required_text("text", 10000);
    if (is_blank(note.text, " \t\r\n")) f.fail("text", "must not be blank");
    if (const auto trial = f.integer("trial_id", 1, max_id)) note.trial_id = *trial;
    f.finish();
    return note;
  });
}

std::optional<std::int64_t> session_id_from(const json& body) {
  return checked([&] {
    JsonFields f(body, "");
    const auto id = f.integer("session_id", 1, max_id);
    f.finish();
    return id ? std::optional<std::int64_t>(*id) : std::nullopt;
  });
}

json protocols_json(const std::vector<ex::Protocol>& templates) {
  json list = json::array();
  for (const auto& p : templates) {
    json j = ex::protocol_json(p);
    j["trials_per_subject"] = p.trials_per_subject();
    j["recorded_trials_per_subject"] = p.recorded_trials_per_subject();
    list.push_back(j);
  }
  return json{{"protocols", list}};
}

json study_json(const ex::Study& s) {
  return json{{"id", s.id},
              {"name", s.name},
              {"protocol_name", s.protocol_name},
              {"protocol", json::parse(s.protocol_json)},
              {"seed", s.seed},
              {"status", ex::name_of(s.status)},
              {"created_at", s.created_at},
              {"subjects", s.subjects}};
}

json studies_json(const std::vector<ex::Study>& studies) {
  json list = json::array();
  for (const auto& s : studies) list.push_back(study_json(s));
  return json{{"studies", list}};
}

json subject_json(const ex::Subject& s) {
  const ex::SubjectAnswers& a = s.answers;
  const auto name = [](const auto& v) { return v ? json(ex::name_of(*v)) : json(nullptr); };
  json j{{"id", s.id},
         {"study_id", s.study_id},
         {"code", s.code},
         {"age", nullable(a.age)},
         {"sex", name(a.sex)},
         {"handedness", name(a.handedness)},
         {"familiarity",
          {{"ball_sports", nullable(a.familiarity.ball_sports)},
           {"video_games", nullable(a.familiarity.video_games)},
           {"rc_models", nullable(a.familiarity.rc_models)}}},
         {"stereo",
          {{"eye_separation_mm", nullable(a.stereo.eye_separation_mm)},
           {"zero_parallax_m", nullable(a.stereo.zero_parallax_m)},
           {"screen_width_m", nullable(a.stereo.screen_width_m)},
           {"mode", name(a.stereo.mode)}}},
         {"status", ex::name_of(s.status)},
         {"created_at", s.created_at}};
  if (s.consent_recorded) j["consent_recorded"] = *s.consent_recorded;
  return j;
}

json subjects_json(const std::vector<ex::Subject>& subjects) {
  json list = json::array();
  for (const auto& s : subjects) list.push_back(subject_json(s));
  return json{{"subjects", list}};
}

json identity_json(std::int64_t subject_id, const ex::SubjectIdentity& who) {
  return json{{"subject_id", subject_id},
              {"full_name", nullable(who.full_name)},
              {"contact", nullable(who.contact)},
              {"consent_given_at", nullable(who.consent_given_at)},
              {"consent_document", nullable(who.consent_document)}};
}

json identity_history_json(std::int64_t subject_id, const std::vector<ex::IdentityChange>& changes) {
  json list = json::array();
  for (const ex::IdentityChange& c : changes) {
    list.push_back(json{{"id", c.id},
                        {"changed_at", c.changed_at},
                        {"changed_by", c.changed_by},
                        {"field", c.field},
                        {"old_value", nullable(c.old_value)},
                        {"new_value", c.new_value}});
  }
  return json{{"subject_id", subject_id}, {"changes", list}};
}

json study_session_json(const ex::StudySession& s) {
  json blocks = json::array();
  for (const ex::Block& b : s.blocks) {
    blocks.push_back(json{{"id", b.id},
                          {"position", b.position},
                          {"kind", ex::name_of(b.kind)},
                          {"condition", b.condition},
                          {"system", b.system},
                          {"interface", b.interface},
                          {"trials", b.trials},
                          {"completed", b.completed},
                          {"recorded_trials", b.recorded_trials},
                          {"redone", b.redone}});
  }
  const auto progress = s.progress();
  return json{{"id", s.id},
              {"study_id", s.study_id},
              {"subject_id", s.subject_id},
              {"state", ex::name_of(s.state)},
              {"square_row", s.square_row},
              {"condition_order", s.condition_order},
              {"seed", s.seed},
              {"session_id", nullable(s.session_id)},
              {"created_at", s.created_at},
              {"started_at", nullable(s.started_at)},
              {"ended_at", nullable(s.ended_at)},
              {"state_reason", nullable(s.state_reason)},
              {"blocks", blocks},
              {"progress", {{"trials", progress.trials}, {"completed", progress.completed}}}};
}

json study_sessions_json(const std::vector<ex::StudySession>& sessions) {
  json list = json::array();
  for (const auto& s : sessions) list.push_back(study_session_json(s));
  return json{{"sessions", list}};
}

json note_json(const ex::Note& n) {
  return json{{"id", n.id},
              {"study_session_id", n.study_session_id},
              {"trial_id", nullable(n.trial_id)},
              {"written_at", n.written_at},
              {"text", n.text}};
}

json notes_json(const std::vector<ex::Note>& notes) {
  json list = json::array();
  for (const auto& n : notes) {
    list.push_back(
        json{{"id", n.id}, {"trial_id", nullable(n.trial_id)}, {"written_at", n.written_at}, {"text", n.text}});
  }
  return json{{"notes", list}};
}

namespace {

// What the trial and the trial table show of a trial alike, with its outcome as each shows it.
json trial_fields(const ex::Trial& t, json outcome) {
  return json{{"id", t.id},
              {"study_session_id", t.study_session_id},
              {"block_id", t.block_id},
              {"condition", t.condition},
              {"system", t.system},
              {"number", t.number},
              {"set_number", t.set_number},
              {"recorded", t.recorded},
              {"state", ex::name_of(t.state)},
              {"redo_of", nullable(t.redo_of)},
              {"started_at_ns", nullable(t.started_at)},
              {"ended_at_ns", nullable(t.ended_at)},
              {"outcome", std::move(outcome)}};
}

}  // namespace

json trial_json(const ex::Trial& t) {
  json j = trial_fields(t, t.outcome_json ? json::parse(*t.outcome_json) : json(nullptr));
  j["redone_by"] = nullable(t.redone_by);
  j["session_id"] = nullable(t.session_id);
  return j;
}

json study_trials_json(const std::vector<ex::StudyTrial>& trials,
                       const std::function<std::optional<std::string>(const ex::StudyTrial&)>& refused_in_run) {
  json list = json::array();
  for (const ex::StudyTrial& row : trials) {
    json outcome = nullptr;
    if (row.trial.outcome_json) {
      // Written by the runner; a row that does not parse is shown as missing rather than failing the listing.
      outcome = json::parse(*row.trial.outcome_json, nullptr, false);
      if (outcome.is_discarded() || !outcome.is_object()) outcome = nullptr;
    }
    json j = trial_fields(row.trial, std::move(outcome));
    j["subject_id"] = row.subject_id;
    j["subject_code"] = row.subject_code;
    j["block_position"] = row.block_position;
    j["block_kind"] = ex::name_of(row.block_kind);
    j["interface"] = row.interface;
    const ex::Trial& t = row.trial;
    std::optional<std::string> why =
        ex::redo_refusal(t.id, t.state, t.redone_by, t.study_session_id, row.session_state);
    if (!why && refused_in_run) why = refused_in_run(row);
    j["redo_allowed"] = !why.has_value();
    j["redo_refusal"] = why ? json(*why) : json(nullptr);
    list.push_back(std::move(j));
  }
  return json{{"trials", list}};
}

json redo_json(const ex::RedoResult& redo) {
  return json{{"trial", trial_json(redo.trial)}, {"redone", trial_json(redo.redone)}};
}

}  // namespace leadtime::server
