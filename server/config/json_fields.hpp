#pragma once

// Reads the fields of one JSON object at an input boundary (config file, HTTP
// body, WebSocket message): each field optional unless asked for as required,
// wrong types and unknown fields refused with leadtime::Error naming the field.

#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>

namespace leadtime::server {

class JsonFields {
 public:
  // `where` prefixes every message ("config 'x.json': "), may be empty.
  JsonFields(const nlohmann::json& object, std::string where);

  [[nodiscard]] std::optional<double> number(const char* key, double lo, double hi);
  [[nodiscard]] std::optional<long long> integer(const char* key, long long lo, long long hi);
  [[nodiscard]] std::optional<std::string> text(const char* key, std::size_t max_length = 4096);
  [[nodiscard]] const nlohmann::json* object(const char* key);
  // The field as it is, of any type, for a reader of its own.
  [[nodiscard]] const nlohmann::json* any(const char* key) { return take(key); }

  [[nodiscard]] double required_number(const char* key, double lo, double hi);
  [[nodiscard]] long long required_integer(const char* key, long long lo, long long hi);
  [[nodiscard]] std::string required_text(const char* key, std::size_t max_length = 4096);

  // Refuses any key that no call above asked for.
  void finish() const;

  [[noreturn]] void fail(const char* key, const std::string& why) const;
  [[nodiscard]] const std::string& where() const noexcept { return where_; }

 private:
  const nlohmann::json* take(const char* key);

  const nlohmann::json& object_;
  std::string where_;
  std::set<std::string> seen_;
};

}  // namespace leadtime::server
