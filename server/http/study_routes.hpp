#pragma once

// The studies and subjects part of the JSON API (docs/protocols.md, README
// "API"): protocols, studies, subjects, a subject's identity kept apart,
// study sessions and their trials. One handler per operation; the routes
// and who may call them are in routes.cpp.

#include "server/http/app_context.hpp"
#include "server/http/route_table.hpp"

namespace leadtime::server {

[[nodiscard]] ApiResponse list_protocols(const RouteCall& call, AppContext& app);

[[nodiscard]] ApiResponse list_studies(const RouteCall& call, AppContext& app);
[[nodiscard]] ApiResponse create_study(const RouteCall& call, AppContext& app);
[[nodiscard]] ApiResponse get_study(const RouteCall& call, AppContext& app);
[[nodiscard]] ApiResponse delete_study(const RouteCall& call, AppContext& app);
[[nodiscard]] ApiResponse archive_study(const RouteCall& call, AppContext& app);
[[nodiscard]] ApiResponse list_study_sessions(const RouteCall& call, AppContext& app);
[[nodiscard]] ApiResponse schedule_study_session(const RouteCall& call, AppContext& app);
[[nodiscard]] ApiResponse list_study_trials(const RouteCall& call, AppContext& app);
[[nodiscard]] ApiResponse list_subjects(const RouteCall& call, AppContext& app);
[[nodiscard]] ApiResponse create_subject(const RouteCall& call, AppContext& app);

[[nodiscard]] ApiResponse get_subject(const RouteCall& call, AppContext& app);
[[nodiscard]] ApiResponse update_subject(const RouteCall& call, AppContext& app);
[[nodiscard]] ApiResponse delete_subject(const RouteCall& call, AppContext& app);
[[nodiscard]] ApiResponse get_identity(const RouteCall& call, AppContext& app);
[[nodiscard]] ApiResponse get_identity_history(const RouteCall& call, AppContext& app);
[[nodiscard]] ApiResponse archive_subject(const RouteCall& call, AppContext& app);

[[nodiscard]] ApiResponse get_study_session(const RouteCall& call, AppContext& app);
[[nodiscard]] ApiResponse list_notes(const RouteCall& call, AppContext& app);
[[nodiscard]] ApiResponse add_note(const RouteCall& call, AppContext& app);
[[nodiscard]] ApiResponse start_study_session(const RouteCall& call, AppContext& app);
[[nodiscard]] ApiResponse pause_study_session(const RouteCall& call, AppContext& app);
[[nodiscard]] ApiResponse resume_study_session(const RouteCall& call, AppContext& app);
[[nodiscard]] ApiResponse abort_study_session(const RouteCall& call, AppContext& app);
[[nodiscard]] ApiResponse cancel_study_session(const RouteCall& call, AppContext& app);
// The experimenter's go on the subject's behalf (StudyRuns::go).
[[nodiscard]] ApiResponse go_study_session(const RouteCall& call, AppContext& app);

[[nodiscard]] ApiResponse get_trial(const RouteCall& call, AppContext& app);
[[nodiscard]] ApiResponse redo_trial(const RouteCall& call, AppContext& app);

}  // namespace leadtime::server
