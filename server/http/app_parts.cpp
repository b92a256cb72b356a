#include "server/http/app_parts.hpp"

#include "server/http/route_replies.hpp"

namespace leadtime::server {

namespace http = boost::beast::http;

storage::Database& database(AppContext& app) {
  if (app.db == nullptr) throw Refusal(http::status::service_unavailable, "no database on this server");
  return *app.db;
}

namespace {

void require_studies(const AppContext& app) {
  if (app.studies == nullptr || app.schedule == nullptr)
    throw Refusal(http::status::service_unavailable, "studies are not available on this server");
}

}  // namespace

experiments::StudyRepository& study_repository(AppContext& app) {
  require_studies(app);
  return *app.studies;
}

experiments::ScheduleRepository& schedule_repository(AppContext& app) {
  require_studies(app);
  return *app.schedule;
}

exports::ExportJobs& export_jobs(AppContext& app) {
  if (app.exports == nullptr)
    throw Refusal(http::status::service_unavailable, "exports are not available on this server");
  return *app.exports;
}

AccessTokens& access_tokens(AppContext& app) {
  if (app.tokens == nullptr)
    throw Refusal(http::status::service_unavailable,
                  "observer tokens and watch links are not available on this server");
  return *app.tokens;
}

}  // namespace leadtime::server
