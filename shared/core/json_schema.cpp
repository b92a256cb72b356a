#include "shared/core/json_schema.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <regex>
#include <vector>

#include "shared/core/error.hpp"

namespace leadtime {

namespace {

using nlohmann::json;
// The schema keeps its order of properties: ajv checks them in that order.
using Document = nlohmann::ordered_json;

constexpr std::string_view draft_2020_12 = "https://json-schema.org/draft/2020-12/schema";
constexpr int none = -1;

enum TypeBit : unsigned {
  null_t = 1,
  boolean_t = 2,
  object_t = 4,
  array_t = 8,
  number_t = 16,
  integer_t = 32,
  string_t = 64
};

struct TypeName {
  std::string_view name;
  unsigned bit;
  std::string_view words;
};
constexpr TypeName type_names[] = {{"object", object_t, "an object"},
                                   {"array", array_t, "an array"},
                                   {"string", string_t, "a string"},
                                   {"number", number_t, "a number"},
                                   {"integer", integer_t, "a whole number"},
                                   {"boolean", boolean_t, "true or false"},
                                   {"null", null_t, "null"}};

// One schema of the document, its keywords compiled; children by index.
struct Node {
  std::string where;            // its place in the document ("#/$defs/ball"), for messages about the schema
  bool accept_nothing = false;  // the schema `false`
  unsigned types = 0;           // 0: any type
  int ref = none;
  std::optional<json> const_value;
  std::vector<json> enum_values;  // empty: no enum
  std::vector<int> all_of;
  int if_node = none;
  int then_node = none;
  int else_node = none;
  std::optional<double> minimum, maximum, exclusive_minimum;
  std::optional<std::size_t> min_items, max_items;
  int items = none;
  std::optional<std::regex> pattern;
  std::string pattern_text;
  std::vector<std::string> required;
  std::vector<std::pair<std::string, int>> properties;
  int additional = none;  // additionalProperties: the schema every undeclared property must match
};

std::string pointer_token(const std::string& key) {
  std::string out;
  for (const char c : key) {
    if (c == '~') {
      out += "~0";
    } else if (c == '/') {
      out += "~1";
    } else {
      out += c;
    }
  }
  return out;
}

std::string number_text(double x) {
  char b[32];
  if (x == std::floor(x) && std::abs(x) < 1e17) {
    std::snprintf(b, sizeof b, "%.0f", x);
  } else {
    std::snprintf(b, sizeof b, "%g", x);
  }
  return b;
}

class Compiler {
 public:
  Compiler(std::string source, std::vector<Node>& nodes) : source_(std::move(source)), nodes_(nodes) {}

  int compile(const Document& schema, const std::string& where) {
    const int index = static_cast<int>(nodes_.size());
    nodes_.emplace_back();
    at_[where] = index;
    Node n;
    n.where = where;
    if (schema.is_boolean()) {
      n.accept_nothing = !schema.get<bool>();
    } else if (!schema.is_object()) {
      fail(where, "a schema must be an object or a boolean");
    } else {
      for (const auto& [key, value] : schema.items()) keyword(n, key, value);
      if (n.then_node != none || n.else_node != none) {
        if (n.if_node == none) fail(where, "'then' and 'else' need an 'if'");
      }
    }
    nodes_[static_cast<std::size_t>(index)] = std::move(n);
    return index;
  }

  // Every $ref to the node compiled at its place (all of the document's schemas are).
  void resolve_refs() {
    for (const auto& [index, target] : refs_) {
      const auto it = at_.find(target);
      Node& n = nodes_[static_cast<std::size_t>(index)];
      if (it == at_.end()) fail(n.where, "$ref '" + target + "' names no schema of this document");
      n.ref = it->second;
    }
  }

 private:
  [[noreturn]] void fail(const std::string& where, const std::string& why) const {
    throw Error(source_ + ": " + where + ": " + why);
  }

  int child(const Document& schema, const std::string& where) {
    if (!schema.is_object() && !schema.is_boolean()) fail(where, "must be a schema (an object or a boolean)");
    return compile(schema, where);
  }

  std::size_t count(const Document& v, const std::string& where) const {
    if (!v.is_number_unsigned()) fail(where, "must be a whole number ≥ 0");
    return v.get<std::size_t>();
  }

  double number(const Document& v, const std::string& where) const {
    if (!v.is_number()) fail(where, "must be a number");
    return v.get<double>();
  }

  unsigned type_bit(const Document& v, const std::string& where) const {
    if (v.is_string()) {
      for (const auto& t : type_names) {
        if (t.name == v.get_ref<const std::string&>()) return t.bit;
      }
    }
    fail(where, "must name a JSON Schema type (object, array, string, number, integer, boolean, null)");
  }

  void keyword(Node& n, const std::string& key, const Document& v) {
    const std::string at = n.where + "/" + pointer_token(key);
    if (key == "$schema") {
      if (n.where != "#" || !v.is_string() || v.get_ref<const std::string&>() != draft_2020_12)
        fail(at, "this validator reads draft 2020-12 (" + std::string(draft_2020_12) + "), at the document's root");
    } else if (key == "$id" || key == "$comment" || key == "title" || key == "description") {
      if (!v.is_string()) fail(at, "must be a string");
    } else if (key == "$defs") {
      if (!v.is_object()) fail(at, "must be an object of schemas");
      for (const auto& [name, schema] : v.items()) (void)child(schema, at + "/" + pointer_token(name));
    } else if (key == "$ref") {
      if (!v.is_string() || v.get_ref<const std::string&>().rfind('#', 0) != 0)
        fail(at, "must be a reference within this document (\"#/$defs/NAME\")");
      refs_.emplace_back(at_.at(n.where), v.get<std::string>());
    } else if (key == "type") {
      if (v.is_array()) {
        if (v.empty()) fail(at, "must name at least one type");
        for (std::size_t i = 0; i < v.size(); ++i) n.types |= type_bit(v[i], at + "/" + std::to_string(i));
      } else {
        n.types = type_bit(v, at);
      }
    } else if (key == "enum") {
      if (!v.is_array() || v.empty()) fail(at, "must be an array of at least one value");
      for (const auto& e : v) n.enum_values.emplace_back(e);
    } else if (key == "const") {
      n.const_value = json(v);
    } else if (key == "allOf") {
      if (!v.is_array() || v.empty()) fail(at, "must be an array of at least one schema");
      for (std::size_t i = 0; i < v.size(); ++i) n.all_of.push_back(child(v[i], at + "/" + std::to_string(i)));
    } else if (key == "if") {
      n.if_node = child(v, at);
    } else if (key == "then") {
      n.then_node = child(v, at);
    } else if (key == "else") {
      n.else_node = child(v, at);
    } else if (key == "minimum") {
      n.minimum = number(v, at);
    } else if (key == "maximum") {
      n.maximum = number(v, at);
    } else if (key == "exclusiveMinimum") {
      n.exclusive_minimum = number(v, at);
    } else if (key == "minItems") {
      n.min_items = count(v, at);
    } else if (key == "maxItems") {
      n.max_items = count(v, at);
    } else if (key == "items") {
      n.items = child(v, at);
    } else if (key == "pattern") {
      if (!v.is_string()) fail(at, "must be a regular expression");
      try {
        n.pattern.emplace(v.get<std::string>(), std::regex::ECMAScript);
      } catch (const std::regex_error& e) {
        fail(at, std::string("is not a regular expression: ") + e.what());
      }
      n.pattern_text = v.get<std::string>();
    } else if (key == "required") {
      if (!v.is_array()) fail(at, "must be an array of property names");
      for (const auto& name : v) {
        if (!name.is_string()) fail(at, "must be an array of property names");
        n.required.push_back(name.get<std::string>());
      }
    } else if (key == "properties") {
      if (!v.is_object()) fail(at, "must be an object of schemas");
      for (const auto& [name, schema] : v.items())
        n.properties.emplace_back(name, child(schema, at + "/" + pointer_token(name)));
    } else if (key == "additionalProperties") {
      n.additional = child(v, at);
    } else {
      fail(at, "keyword '" + key + "' is not supported (shared/core/json_schema.hpp lists those that are)");
    }
  }

  std::string source_;
  std::vector<Node>& nodes_;
  std::map<std::string, int> at_;                  // each schema's node by its place in the document
  std::vector<std::pair<int, std::string>> refs_;  // node, the place its $ref names
};

bool has_type(unsigned types, const json& v) {
  if ((types & null_t) && v.is_null()) return true;
  if ((types & boolean_t) && v.is_boolean()) return true;
  if ((types & object_t) && v.is_object()) return true;
  if ((types & array_t) && v.is_array()) return true;
  if ((types & string_t) && v.is_string()) return true;
  if ((types & number_t) && v.is_number()) return true;
  if (types & integer_t) {
    if (v.is_number_integer()) return true;
    if (v.is_number_float()) return v.get<double>() == std::floor(v.get<double>());
  }
  return false;
}

std::string type_words(unsigned types) {
  std::string out = "must be ";
  bool first = true;
  for (const auto& t : type_names) {
    if (!(types & t.bit)) continue;
    out += (first ? "" : " or ") + std::string(t.words);
    first = false;
  }
  return out;
}

std::string range_words(const Node& n) {
  const bool whole = (n.types & integer_t) && !(n.types & number_t);
  const std::string prefix = whole ? "must be a whole number " : "must be finite, ";
  if (n.minimum && n.maximum) {
    if (!whole && *n.minimum == -*n.maximum) return prefix + "within ±" + number_text(*n.maximum);
    return prefix + "from " + number_text(*n.minimum) + " to " + number_text(*n.maximum);
  }
  std::string bounds;
  if (n.minimum) bounds = "≥ " + number_text(*n.minimum);
  if (n.exclusive_minimum) bounds = "> " + number_text(*n.exclusive_minimum);
  if (n.maximum) bounds += (bounds.empty() ? "≤ " : " and ≤ ") + number_text(*n.maximum);
  return prefix + bounds;
}

std::string items_words(const Node& n) {
  if (n.min_items && n.max_items) {
    if (*n.min_items == *n.max_items) return "must be an array of " + std::to_string(*n.max_items) + " items";
    return "must have " + std::to_string(*n.min_items) + " to " + std::to_string(*n.max_items) + " items";
  }
  if (n.max_items) return "must have at most " + std::to_string(*n.max_items) + " items";
  return "must have at least " + std::to_string(n.min_items.value_or(0)) + " items";
}

std::string enum_words(const Node& n) {
  std::string out = "must be one of ";
  for (std::size_t i = 0; i < n.enum_values.size(); ++i) out += (i ? ", " : "") + n.enum_values[i].dump();
  return out;
}

// One validation: walks the instance, keeping the path to the value being checked.
class Checker {
 public:
  Checker(const std::vector<Node>& nodes, bool quiet) : nodes_(nodes), quiet_(quiet) {}

  [[nodiscard]] bool check(int index, const json& v) {
    const Node& n = nodes_[static_cast<std::size_t>(index)];
    if (n.accept_nothing) return fail("is not allowed here");
    if (n.types != 0 && !has_type(n.types, v)) return fail(type_words(n.types));
    if (n.ref != none && !check(n.ref, v)) return false;
    if (n.const_value && v != *n.const_value) return fail("must be " + n.const_value->dump());
    if (!n.enum_values.empty() && std::find(n.enum_values.begin(), n.enum_values.end(), v) == n.enum_values.end())
      return fail(enum_words(n));
    for (const int part : n.all_of) {
      if (!check(part, v)) return false;
    }
    if (n.if_node != none) {
      const int branch = Checker(nodes_, true).check(n.if_node, v) ? n.then_node : n.else_node;
      if (branch != none && !check(branch, v)) return false;
    }
    if (v.is_number()) {
      const double x = v.get<double>();
      if ((n.maximum && x > *n.maximum) || (n.minimum && x < *n.minimum) ||
          (n.exclusive_minimum && x <= *n.exclusive_minimum))
        return fail(range_words(n));
    }
    if (n.pattern && v.is_string() && !std::regex_search(v.get_ref<const std::string&>(), *n.pattern))
      return fail("must match " + n.pattern_text);
    if (v.is_array()) return check_array(n, v);
    if (v.is_object()) return check_object(n, v);
    return true;
  }

  [[nodiscard]] SchemaViolation violation() && { return std::move(violation_); }

 private:
  struct Segment {
    const std::string* key;  // null: an array index
    std::size_t index;
  };

  bool check_array(const Node& n, const json& v) {
    if ((n.max_items && v.size() > *n.max_items) || (n.min_items && v.size() < *n.min_items))
      return fail(items_words(n));
    if (n.items == none) return true;
    for (std::size_t i = 0; i < v.size(); ++i) {
      path_.push_back({nullptr, i});
      if (!check(n.items, v[i])) return false;
      path_.pop_back();
    }
    return true;
  }

  bool check_object(const Node& n, const json& v) {
    for (const auto& key : n.required) {
      if (!v.contains(key)) {
        path_.push_back({&key, 0});
        return fail("is required");
      }
    }
    if (n.additional != none) {
      for (auto it = v.begin(); it != v.end(); ++it) {
        const bool declared =
            std::any_of(n.properties.begin(), n.properties.end(), [&](const auto& p) { return p.first == it.key(); });
        if (declared) continue;
        path_.push_back({&it.key(), 0});
        if (!check(n.additional, it.value())) return false;
        path_.pop_back();
      }
    }
    for (const auto& [key, child] : n.properties) {
      const auto it = v.find(key);
      if (it == v.end()) continue;
      path_.push_back({&key, 0});
      if (!check(child, *it)) return false;
      path_.pop_back();
    }
    return true;
  }

  bool fail(std::string message) {
    if (quiet_) return false;
    std::string path;
    for (const auto& s : path_) {
      if (s.key == nullptr) {
        path += "[" + std::to_string(s.index) + "]";
      } else {
        path += (path.empty() ? "" : ".") + *s.key;
      }
    }
    violation_ = {std::move(path), std::move(message)};
    return false;
  }

  const std::vector<Node>& nodes_;
  bool quiet_;  // an `if`: only whether it matches counts
  std::vector<Segment> path_;
  SchemaViolation violation_;
};

}  // namespace

struct JsonSchema::Compiled {
  std::vector<Node> nodes;
  std::map<std::string, int, std::less<>> defs;  // the root's $defs by name
};

JsonSchema::JsonSchema(std::string_view text, const std::string& source) {
  const Document document = Document::parse(text, nullptr, false);
  if (document.is_discarded()) throw Error(source + ": not valid JSON");
  if (!document.is_object()) throw Error(source + ": a schema document must be a JSON object");
  auto compiled = std::make_shared<Compiled>();
  Compiler compiler(source, compiled->nodes);
  (void)compiler.compile(document, "#");
  compiler.resolve_refs();
  for (std::size_t i = 0; i < compiled->nodes.size(); ++i) {
    const std::string& where = compiled->nodes[i].where;
    constexpr std::string_view prefix = "#/$defs/";
    if (where.rfind(prefix, 0) == 0 && where.find('/', prefix.size()) == std::string::npos)
      compiled->defs.emplace(where.substr(prefix.size()), static_cast<int>(i));
  }
  compiled_ = std::move(compiled);
}

std::optional<SchemaViolation> JsonSchema::validate(const nlohmann::json& instance) const {
  Checker checker(compiled_->nodes, false);
  if (checker.check(0, instance)) return std::nullopt;
  return std::move(checker).violation();
}

std::optional<SchemaViolation> JsonSchema::validate(const nlohmann::json& instance, std::string_view def) const {
  const auto it = compiled_->defs.find(def);
  if (it == compiled_->defs.end()) throw Error("schema has no $defs/" + std::string(def));
  Checker checker(compiled_->nodes, false);
  if (checker.check(it->second, instance)) return std::nullopt;
  return std::move(checker).violation();
}

bool JsonSchema::has_def(std::string_view def) const noexcept {
  return compiled_->defs.contains(def);
}

}  // namespace leadtime
