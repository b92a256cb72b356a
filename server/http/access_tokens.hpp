#pragma once

// The tokens the experimenter hands out (docs/access.md): observer tokens,
// which read the study data, kept hashed in the database
// (migrations/0011_observer_tokens.sql) so that they outlive a restart; and
// each live session's watch link, which lets a console watch it, kept in
// memory as long as the server runs (a session does not outlive it either).
// Also the count of every refusal, by reason, for the API to show.

#include <array>
#include <chrono>
#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace leadtime::storage {
class Database;
}  // namespace leadtime::storage

namespace leadtime::server {

struct ObserverToken {
  std::int64_t id = 0;
  std::string label;
  std::string created_at;                 // UTC, "2026-12-24T15:04:05.123Z"
  std::optional<std::string> expires_at;  // none: until revoked
  std::optional<std::string> revoked_at;
  bool expired = false;  // expires_at has passed
};

// What a token presented for a route turned out to be.
enum class TokenVerdict : std::uint8_t { valid, unknown, revoked, expired };

// Why a request was refused (docs/access.md#refusals), each counted.
enum class AccessRefusal : std::uint8_t {
  no_token,     // a token was needed and none came
  wrong_token,  // a token this server does not know for the route
  revoked,      // an observer token or watch link that was revoked
  expired,      // an observer token past its expiry
  read_only,    // an observer token on a write
  count_
};

class AccessTokens {
 public:
  // The longest an observer token may last, and the longest label.
  static constexpr std::chrono::seconds max_lifetime{std::chrono::hours(24 * 366)};
  static constexpr std::size_t max_label = 100;

  // `db`: the server's connection (io thread); migrated.
  explicit AccessTokens(storage::Database& db);

  struct Made {
    ObserverToken row;
    std::string token;  // shown this once
  };
  // A new observer token. Throws Refusal (400) naming a label that is empty
  // or too long, or a lifetime outside 1 s … max_lifetime.
  [[nodiscard]] Made make_observer(std::string_view label, std::optional<std::chrono::seconds> lifetime);
  // Every observer token, newest first.
  [[nodiscard]] std::vector<ObserverToken> observers() const;
  // Revokes it (a second time keeps the first revocation's time); nothing when there is no such token.
  [[nodiscard]] std::optional<ObserverToken> revoke_observer(std::int64_t id);
  // The observer token `token` is; its id when valid.
  struct Check {
    TokenVerdict verdict = TokenVerdict::unknown;
    std::optional<ObserverToken> row = std::nullopt;
  };
  [[nodiscard]] Check check_observer(std::string_view token) const;

  // A session's watch link: a new one replaces (and so revokes) the old.
  [[nodiscard]] std::string make_watch(std::int64_t session_id);
  [[nodiscard]] std::optional<std::string> watch_token(std::int64_t session_id) const;
  // False when the session has none.
  [[nodiscard]] bool revoke_watch(std::int64_t session_id);
  [[nodiscard]] TokenVerdict check_watch(std::int64_t session_id, std::string_view token) const;

  void count(AccessRefusal why) noexcept { ++refused_[static_cast<std::size_t>(why)]; }
  // {"no_token": n, "wrong_token": n, "revoked": n, "expired": n, "read_only": n}
  [[nodiscard]] nlohmann::json refusals_json() const;

 private:
  struct Watch {
    std::string token;                        // empty once revoked
    std::vector<std::string> revoked_sha256;  // the session's earlier links
  };
  storage::Database& db_;
  std::map<std::int64_t, Watch> watches_;
  std::array<std::uint64_t, static_cast<std::size_t>(AccessRefusal::count_)> refused_{};
};

// An observer token as the API shows it (never the token): id, label,
// created_at, expires_at, revoked_at, state ("active", "expired", "revoked").
[[nodiscard]] nlohmann::json observer_token_json(const ObserverToken& t);

}  // namespace leadtime::server
