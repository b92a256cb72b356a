#include "server/http/access_tokens.hpp"

#include <algorithm>

#include "server/config/config_digest.hpp"
#include "server/http/access.hpp"
#include "server/http/route_replies.hpp"
#include "server/storage/database.hpp"
#include "server/storage/named_row.hpp"
#include "shared/core/random_token.hpp"

namespace leadtime::server {

using nlohmann::json;

namespace {

// Tokens are 64 random hex digits, so one unsalted SHA-256 is enough to keep
// the database from holding anything that admits.
std::string hash_of(std::string_view token) {
  return sha256_hex(std::string(token));
}

constexpr const char* observer_select =
    "SELECT id, label, created_at, expires_at, revoked_at, "
    "(expires_at IS NOT NULL AND expires_at <= strftime('%Y-%m-%dT%H:%M:%fZ', 'now')) AS expired "
    "FROM observer_tokens";

ObserverToken observer_row(const storage::NamedRow& r) {
  return ObserverToken{r.integer("id"),
                       r.text("label"),
                       r.text("created_at"),
                       r.optional_text("expires_at"),
                       r.optional_text("revoked_at"),
                       r.integer("expired") != 0};
}

std::optional<ObserverToken> observer_where(storage::Database& db, const std::string& where, const std::string& value) {
  storage::Statement q(db, std::string(observer_select) + " WHERE " + where + " = ?1");
  q.bind(1, std::string_view(value));
  if (!q.step()) return std::nullopt;
  return observer_row(storage::NamedRow(q));
}

}  // namespace

AccessTokens::AccessTokens(storage::Database& db) : db_(db) {}

AccessTokens::Made AccessTokens::make_observer(std::string_view label, std::optional<std::chrono::seconds> lifetime) {
  if (label.empty() || label.size() > max_label) {
    throw bad_request("field 'label': give the observer token a label of 1 to " + std::to_string(max_label) +
                      " characters (whom it is for)");
  }
  if (lifetime && (lifetime->count() < 1 || *lifetime > max_lifetime)) {
    throw bad_request("field 'expires_in_s': from 1 to " + std::to_string(max_lifetime.count()) +
                      " seconds (366 days), or left out for a token that lasts until revoked");
  }
  Made made;
  made.token = make_token();
  storage::Statement insert(db_,
                            "INSERT INTO observer_tokens(label, token_sha256, expires_at) VALUES (?1, ?2, "
                            "CASE WHEN ?3 IS NULL THEN NULL ELSE "
                            "strftime('%Y-%m-%dT%H:%M:%fZ', 'now', '+' || ?3 || ' seconds') END)");
  insert.bind(1, label).bind(2, std::string_view(hash_of(made.token)));
  if (lifetime) {
    insert.bind(3, static_cast<std::int64_t>(lifetime->count()));
  } else {
    insert.bind_null(3);
  }
  insert.run();
  made.row = *observer_where(db_, "id", std::to_string(db_.last_insert_rowid()));
  return made;
}

std::vector<ObserverToken> AccessTokens::observers() const {
  storage::Statement q(db_, std::string(observer_select) + " ORDER BY id DESC");
  std::vector<ObserverToken> list;
  while (q.step()) list.push_back(observer_row(storage::NamedRow(q)));
  return list;
}

std::optional<ObserverToken> AccessTokens::revoke_observer(std::int64_t id) {
  storage::Statement revoke(db_,
                            "UPDATE observer_tokens SET revoked_at = strftime('%Y-%m-%dT%H:%M:%fZ', 'now') "
                            "WHERE id = ?1 AND revoked_at IS NULL");
  revoke.bind(1, id).run();
  return observer_where(db_, "id", std::to_string(id));
}

AccessTokens::Check AccessTokens::check_observer(std::string_view token) const {
  auto row = observer_where(db_, "token_sha256", hash_of(token));
  if (!row) return {};
  const TokenVerdict verdict = row->revoked_at ? TokenVerdict::revoked
                               : row->expired  ? TokenVerdict::expired
                                               : TokenVerdict::valid;
  return {verdict, std::move(row)};
}

std::string AccessTokens::make_watch(std::int64_t session_id) {
  Watch& w = watches_[session_id];
  if (!w.token.empty()) w.revoked_sha256.push_back(hash_of(w.token));
  w.token = make_token();
  return w.token;
}

std::optional<std::string> AccessTokens::watch_token(std::int64_t session_id) const {
  const auto it = watches_.find(session_id);
  if (it == watches_.end() || it->second.token.empty()) return std::nullopt;
  return it->second.token;
}

bool AccessTokens::revoke_watch(std::int64_t session_id) {
  const auto it = watches_.find(session_id);
  if (it == watches_.end() || it->second.token.empty()) return false;
  it->second.revoked_sha256.push_back(hash_of(it->second.token));
  it->second.token.clear();
  return true;
}

TokenVerdict AccessTokens::check_watch(std::int64_t session_id, std::string_view token) const {
  const auto it = watches_.find(session_id);
  if (it == watches_.end()) return TokenVerdict::unknown;
  if (same_token(token, it->second.token)) return TokenVerdict::valid;
  const std::string hash = hash_of(token);
  const auto& old = it->second.revoked_sha256;
  return std::find(old.begin(), old.end(), hash) != old.end() ? TokenVerdict::revoked : TokenVerdict::unknown;
}

json AccessTokens::refusals_json() const {
  const auto n = [&](AccessRefusal r) { return refused_[static_cast<std::size_t>(r)]; };
  return json{{"no_token", n(AccessRefusal::no_token)},
              {"wrong_token", n(AccessRefusal::wrong_token)},
              {"revoked", n(AccessRefusal::revoked)},
              {"expired", n(AccessRefusal::expired)},
              {"read_only", n(AccessRefusal::read_only)}};
}

json observer_token_json(const ObserverToken& t) {
  const auto text_or_null = [](const std::optional<std::string>& s) { return s ? json(*s) : json(nullptr); };
  return json{{"id", t.id},
              {"label", t.label},
              {"created_at", t.created_at},
              {"expires_at", text_or_null(t.expires_at)},
              {"revoked_at", text_or_null(t.revoked_at)},
              {"state", t.revoked_at ? "revoked"
                        : t.expired  ? "expired"
                                     : "active"}};
}

}  // namespace leadtime::server
