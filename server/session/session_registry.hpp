#pragma once

// All sessions: the active ones, each with its link, and the ended ones, read
// back from the database. Used only from the io_context thread.

#include <boost/asio/io_context.hpp>
#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "server/config/server_config.hpp"
#include "server/session/session.hpp"
#include "server/storage/database.hpp"
#include "server/storage/recorder.hpp"
#include "shared/core/clock.hpp"

namespace leadtime::server {

class SessionRegistry {
 public:
  // Marks sessions left active by an earlier run as ended: their links died
  // with that process.
  SessionRegistry(boost::asio::io_context& ioc, const ServerConfig& config, const Clock& clock,
                  const wire::LinkKey& key, storage::Recorder& recorder, storage::Database& db,
                  const SiteWorld* world = nullptr);
  ~SessionRegistry();

  // What a session may run with other than the server's configuration (a
  // study's protocol: docs/protocols.md): a fixed τv, and a link emulated
  // both ways.
  struct Settings {
    std::optional<std::chrono::milliseconds> virtual_delay;
    std::optional<link::LinkProfile> link_emulation;
  };
  struct Created {
    std::shared_ptr<Session> session;
    std::string conflict;  // the agent is in use by another session
    std::string failure;   // the session could not be set up (its link would not open)
  };
  [[nodiscard]] Created create(const std::string& name, const Endpoint& agent, const Settings& settings = {});

  [[nodiscard]] std::shared_ptr<Session> find_active(std::int64_t id) const;
  // Ends an active session; false if it is not active.
  bool end(std::int64_t id);
  void end_all();

  [[nodiscard]] std::optional<nlohmann::json> session_json(std::int64_t id) const;
  [[nodiscard]] nlohmann::json list_json() const;
  [[nodiscard]] std::size_t active_count() const noexcept { return active_.size(); }

 private:
  [[nodiscard]] nlohmann::json row_json(storage::Statement& row) const;
  [[nodiscard]] nlohmann::json provenance_json(std::int64_t id) const;

  boost::asio::io_context& ioc_;
  const ServerConfig& config_;
  const Clock& clock_;
  const wire::LinkKey& key_;
  storage::Recorder& recorder_;
  storage::Database& db_;
  const SiteWorld* world_;
  std::map<std::int64_t, std::shared_ptr<Session>> active_;
};

}  // namespace leadtime::server
