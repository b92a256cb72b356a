#include "server/http/routes.hpp"

#include "server/http/access_routes.hpp"
#include "server/http/analysis_routes.hpp"
#include "server/http/export_routes.hpp"
#include "server/http/sample_routes.hpp"
#include "server/http/session_routes.hpp"
#include "server/http/socket_routes.hpp"
#include "server/http/study_routes.hpp"

namespace leadtime::server {

namespace {

using enum boost::beast::http::verb;

// The 404s of an {id} that is not a positive whole number, as each part of
// the API has always said them.
constexpr std::string_view no_session = "no session '{id}': ids are positive whole numbers";
constexpr std::string_view no_route = "no route for {path}";
constexpr std::string_view no_active_session = "no active session '{id}'";

// Who may call what: docs/access.md. What holds data about the subjects
// (their answers, schedules, notes, trials, every recorded stream, analyses,
// replays) is read with a token, an observer's at least; what is open tells
// nothing about them. Allow lists a path's methods in the order GET, POST,
// PUT, PATCH, DELETE.
std::vector<Route> route_list() {
  return {
      // The server.
      {get, "/api/health", Who::anyone, get_health},
      {get, "/api/version", Who::anyone, get_version},
      {get, "/api/world", Who::anyone, get_world},
      // Access: whom a token makes the caller; observer tokens.
      {get, "/api/access", Who::reader, get_access},
      {get, "/api/observer-tokens", Who::experimenter, list_observer_tokens},
      {post, "/api/observer-tokens", Who::experimenter, create_observer_token},
      {delete_, "/api/observer-tokens/{id}", Who::experimenter, revoke_observer_token, no_route},
      // Teleoperation sessions: the experimenter makes and ends them and hands out watch links; the operator
      // asks for throws. The list and a session's record leave the subject out.
      {get, "/api/sessions", Who::anyone, list_sessions},
      {post, "/api/sessions", Who::experimenter_or_practice, create_session},
      {get, "/api/sessions/{id}", Who::anyone, get_session, no_session},
      {delete_, "/api/sessions/{id}", Who::experimenter_or_practice, end_session, no_session},
      {post, "/api/sessions/{id}/throws", Who::experimenter_or_operator, request_throw, no_session},
      {get, "/api/sessions/{id}/samples", Who::reader, session_samples},
      {get, "/api/sessions/{id}/watch-link", Who::experimenter, get_watch_link, no_session},
      {post, "/api/sessions/{id}/watch-link", Who::experimenter, create_watch_link, no_session},
      {delete_, "/api/sessions/{id}/watch-link", Who::experimenter, revoke_watch_link, no_session},
      {get, "/api/sessions/{id}/join-link", Who::experimenter, get_join_link, no_session},
      {post, "/api/sessions/{id}/join-link", Who::experimenter, reissue_join_link, no_session},
      // Studies: readers read; the experimenter writes.
      {get, "/api/protocols", Who::anyone, list_protocols},
      {get, "/api/studies", Who::reader, list_studies},
      {post, "/api/studies", Who::experimenter, create_study},
      {get, "/api/studies/{id}", Who::reader, get_study, no_route},
      {delete_, "/api/studies/{id}", Who::experimenter, delete_study, no_route},
      {post, "/api/studies/{id}/archive", Who::experimenter, archive_study, no_route},
      {get, "/api/studies/{id}/sessions", Who::reader, list_study_sessions, no_route},
      {post, "/api/studies/{id}/sessions", Who::experimenter, schedule_study_session, no_route},
      {get, "/api/studies/{id}/trials", Who::reader, list_study_trials, no_route},
      {get, "/api/studies/{id}/subjects", Who::reader, list_subjects, no_route},
      {post, "/api/studies/{id}/subjects", Who::experimenter, create_subject, no_route},
      {get, "/api/studies/{id}/analyses", Who::reader, study_analyses, no_route},
      // Subjects: a subject's identity is the experimenter's alone, even to read.
      {get, "/api/subjects/{id}", Who::reader, get_subject, no_route},
      {patch, "/api/subjects/{id}", Who::experimenter, update_subject, no_route},
      {delete_, "/api/subjects/{id}", Who::experimenter, delete_subject, no_route},
      {get, "/api/subjects/{id}/identity", Who::experimenter, get_identity, no_route},
      {get, "/api/subjects/{id}/identity/history", Who::experimenter, get_identity_history, no_route},
      {post, "/api/subjects/{id}/archive", Who::experimenter, archive_subject, no_route},
      // Study sessions and their trials.
      {get, "/api/study-sessions/{id}", Who::reader, get_study_session, no_route},
      {get, "/api/study-sessions/{id}/notes", Who::reader, list_notes, no_route},
      {post, "/api/study-sessions/{id}/notes", Who::experimenter, add_note, no_route},
      {post, "/api/study-sessions/{id}/start", Who::experimenter, start_study_session, no_route},
      {post, "/api/study-sessions/{id}/pause", Who::experimenter, pause_study_session, no_route},
      {post, "/api/study-sessions/{id}/resume", Who::experimenter, resume_study_session, no_route},
      {post, "/api/study-sessions/{id}/abort", Who::experimenter, abort_study_session, no_route},
      {post, "/api/study-sessions/{id}/go", Who::experimenter, go_study_session, no_route},
      {post, "/api/study-sessions/{id}/cancel", Who::experimenter, cancel_study_session, no_route},
      {get, "/api/trials/{id}", Who::reader, get_trial, no_route},
      {post, "/api/trials/{id}/redo", Who::experimenter, redo_trial, no_route},
      {get, "/api/trials/{id}/samples", Who::reader, trial_samples, no_route},
      // Exports: the experimenter's alone.
      {get, "/api/exports", Who::experimenter, list_exports},
      {post, "/api/exports", Who::experimenter, start_export},
      {get, "/api/exports/{id}", Who::experimenter, get_export, no_route},
      {get, "/api/exports/{id}/file", Who::experimenter, get_export_file, no_route},
      // WebSockets: a console operates with the join token or watches with the watch link, a haptic bridge
      // operates, a reader watches a replay.
      {get, "/ws/sessions/{id}", Who::watcher_or_operator, join_console, no_active_session},
      {get, "/ws/sessions/{id}/haptics", Who::session_operator, join_bridge, no_active_session},
      {get, "/ws/replay/trials/{id}", Who::reader, replay_trial,
       "no replay of 'trials/{id}': ids are positive whole numbers"},
      {get, "/ws/replay/sessions/{id}", Who::reader, replay_session,
       "no replay of 'sessions/{id}': ids are positive whole numbers"},
  };
}

}  // namespace

const RouteTable& server_routes() {
  static const RouteTable table(route_list());
  return table;
}

}  // namespace leadtime::server
