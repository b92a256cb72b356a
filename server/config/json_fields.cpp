#include "server/config/json_fields.hpp"

#include <cmath>
#include <sstream>

#include "shared/core/error.hpp"

namespace leadtime::server {
namespace {

std::string shown(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

}  // namespace

JsonFields::JsonFields(const nlohmann::json& object, std::string where) : object_(object), where_(std::move(where)) {
  if (!object_.is_object()) throw Error(where_ + "expected a JSON object");
}

const nlohmann::json* JsonFields::take(const char* key) {
  seen_.insert(key);
  const auto it = object_.find(key);
  return it == object_.end() ? nullptr : &*it;
}

void JsonFields::fail(const char* key, const std::string& why) const {
  throw Error(where_ + "field '" + std::string(key) + "' " + why);
}

std::optional<double> JsonFields::number(const char* key, double lo, double hi) {
  const auto* v = take(key);
  if (v == nullptr) return std::nullopt;
  if (!v->is_number() || !std::isfinite(v->get<double>()) || v->get<double>() < lo || v->get<double>() > hi) {
    fail(key, "must be a number from " + shown(lo) + " to " + shown(hi));
  }
  return v->get<double>();
}

std::optional<long long> JsonFields::integer(const char* key, long long lo, long long hi) {
  const auto* v = take(key);
  if (v == nullptr) return std::nullopt;
  const std::string why = "must be a whole number from " + std::to_string(lo) + " to " + std::to_string(hi);
  if (!v->is_number_integer()) fail(key, why);
  if (v->is_number_unsigned() && v->get<unsigned long long>() > static_cast<unsigned long long>(hi)) fail(key, why);
  const long long n = v->get<long long>();
  if (n < lo || n > hi) fail(key, why);
  return n;
}

std::optional<std::string> JsonFields::text(const char* key, std::size_t max_length) {
  const auto* v = take(key);
  if (v == nullptr) return std::nullopt;
  if (!v->is_string()) fail(key, "must be a string");
  const auto& s = v->get_ref<const std::string&>();
  if (s.size() > max_length) fail(key, "must be at most " + std::to_string(max_length) + " characters");
  return s;
}

const nlohmann::json* JsonFields::object(const char* key) {
  const auto* v = take(key);
  if (v != nullptr && !v->is_object()) fail(key, "must be an object");
  return v;
}

double JsonFields::required_number(const char* key, double lo, double hi) {
  const auto v = number(key, lo, hi);
  if (!v) fail(key, "is required (a number from " + shown(lo) + " to " + shown(hi) + ")");
  return *v;
}

long long JsonFields::required_integer(const char* key, long long lo, long long hi) {
  const auto v = integer(key, lo, hi);
  if (!v) fail(key, "is required (a whole number)");
  return *v;
}

std::string JsonFields::required_text(const char* key, std::size_t max_length) {
  auto v = text(key, max_length);
  if (!v) fail(key, "is required (a string)");
  return *std::move(v);
}

void JsonFields::finish() const {
  for (const auto& item : object_.items()) {
    if (!seen_.contains(item.key())) throw Error(where_ + "unknown field '" + item.key() + "'");
  }
}

}  // namespace leadtime::server
