#include "server/session/session_registry.hpp"

#include "server/storage/provenance_row.hpp"
#include "shared/core/error.hpp"
#include "shared/core/random_token.hpp"

namespace leadtime::server {

using nlohmann::json;

namespace {

constexpr const char* select_columns =
    "SELECT id, name, kind, agent, status, virtual_delay_ms, created_at, ended_at FROM sessions";

}  // namespace

SessionRegistry::SessionRegistry(boost::asio::io_context& ioc, const ServerConfig& config, const Clock& clock,
                                 const wire::LinkKey& key, storage::Recorder& recorder, storage::Database& db,
                                 const SiteWorld* world)
    : ioc_(ioc), config_(config), clock_(clock), key_(key), recorder_(recorder), db_(db), world_(world) {
  db_.exec(
      "UPDATE sessions SET status = 'ended', ended_at = strftime('%Y-%m-%dT%H:%M:%fZ', 'now') "
      "WHERE status = 'active'",
      "ending sessions left active by an earlier run");
}

SessionRegistry::~SessionRegistry() { end_all(); }

SessionRegistry::Created SessionRegistry::create(const std::string& name, const Endpoint& agent,
                                                 const Settings& settings) {
  for (const auto& [id, s] : active_) {
    if (s->info().agent.host == agent.host && s->info().agent.port == agent.port) {
      return {nullptr, "agent " + agent.to_string() + " is already driven by active session " + std::to_string(id) +
                           "; end it first (DELETE /api/sessions/" + std::to_string(id) + ")",
              ""};
    }
  }
  ServerConfig config = config_;
  if (settings.virtual_delay) {
    config.virtual_delay = *settings.virtual_delay;
    config.adaptive_virtual_delay = false;
  }
  if (settings.link_emulation) config.emulate_to_agent = config.emulate_from_agent = *settings.link_emulation;
  storage::Statement insert(db_,
                            "INSERT INTO sessions(name, kind, agent, status, virtual_delay_ms) "
                            "VALUES (?, ?, ?, 'active', ?) RETURNING id, created_at");
  // A room with an arm makes every session a catching one.
  const bool catching = world_ != nullptr && world_->map().arm.has_value();
  insert.bind(1, name)
      .bind(2, std::string_view(catching ? "catching" : "driving"))
      .bind(3, agent.to_string())
      .bind(4, static_cast<double>(config.virtual_delay.count()));
  if (!insert.step()) return {nullptr, "", "the database did not return the new session"};
  SessionInfo info{insert.column_int(0), name, agent, insert.column_text(1), make_token()};
  insert.reset();
  if (info.name.empty()) {
    info.name = "session " + std::to_string(info.id);
    storage::Statement rename(db_, "UPDATE sessions SET name = ? WHERE id = ?");
    rename.bind(1, info.name).bind(2, info.id).run();
  }
  std::shared_ptr<Session> session;
  try {
    session = std::make_shared<Session>(ioc_, info, config, clock_, key_, recorder_, world_);
  } catch (const Error& e) {
    // Nothing refers to the row yet: a session that never started leaves no trace.
    storage::Statement remove(db_, "DELETE FROM sessions WHERE id = ?");
    remove.bind(1, info.id).run();
    return {nullptr, "", e.what()};
  }
  // The first provenance row now, on this connection, so the session is never without one.
  storage::ProvenanceWriter(db_).write(session->provenance_row());
  session->start();
  active_.emplace(info.id, session);
  return {session, "", ""};
}

std::shared_ptr<Session> SessionRegistry::find_active(std::int64_t id) const {
  const auto it = active_.find(id);
  return it == active_.end() ? nullptr : it->second;
}

bool SessionRegistry::end(std::int64_t id) {
  const auto it = active_.find(id);
  if (it == active_.end()) return false;
  it->second->stop();
  active_.erase(it);
  storage::Statement update(db_,
                            "UPDATE sessions SET status = 'ended', ended_at = strftime('%Y-%m-%dT%H:%M:%fZ', 'now') "
                            "WHERE id = ?");
  update.bind(1, id).run();
  // Write its last records now rather than at the next interval; the network
  // thread does not wait for the disk.
  recorder_.request_flush();
  return true;
}

void SessionRegistry::end_all() {
  while (!active_.empty()) end(active_.begin()->first);
}

json SessionRegistry::row_json(storage::Statement& row) const {
  const std::int64_t id = row.column_int(0);
  json j = {
      {"id", id},
      {"name", row.column_text(1)},
      {"kind", row.column_text(2)},
      {"agent", row.column_text(3)},
      {"status", row.column_text(4)},
      {"virtual_delay_ms", row.column_double(5)},
      {"created_at", row.column_text(6)},
      {"ended_at", row.column_is_null(7) ? json() : json(row.column_text(7))},
      // What the agent says (Session::simulated); unknown for an ended session.
      {"simulated_robot", nullptr},
  };
  if (const auto session = find_active(id)) j.update(session->live_json());
  return j;
}

std::optional<json> SessionRegistry::session_json(std::int64_t id) const {
  storage::Statement q(db_, std::string(select_columns) + " WHERE id = ?");
  q.bind(1, id);
  if (!q.step()) return std::nullopt;
  json j = row_json(q);
  j["provenance"] = provenance_json(id);
  return j;
}

// The row as last committed (a change reaches it with the recorder's next batch); null for a session made before it existed.
json SessionRegistry::provenance_json(std::int64_t id) const {
  storage::Statement q(db_,
                       "SELECT server_version, config_sha256, tau_v_ms, link, input_device, stereo_mode, recorded_at "
                       "FROM session_provenance WHERE session_id = ?");
  q.bind(1, id);
  if (!q.step()) return json();
  const auto text_or_null = [&](int column) { return q.column_is_null(column) ? json() : json(q.column_text(column)); };
  return json{{"server_version", q.column_text(0)},
              {"config_sha256", q.column_text(1)},
              {"tau_v_ms", q.column_double(2)},
              {"link", json::parse(q.column_text(3), nullptr, false)},
              {"input_device", text_or_null(4)},
              {"stereo_mode", text_or_null(5)},
              {"recorded_at", q.column_text(6)}};
}

json SessionRegistry::list_json() const {
  storage::Statement q(db_, std::string(select_columns) + " ORDER BY id DESC");
  json sessions = json::array();
  while (q.step()) sessions.push_back(row_json(q));
  return {{"sessions", sessions}};
}

}  // namespace leadtime::server
