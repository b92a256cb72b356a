#pragma once

// A JSON Schema (draft 2020-12) validator for exactly the keywords the
// project's schemas use (docs/console-frames.schema.json): type, enum,
// const, $ref (to a place in the same document), allOf, if/then/else,
// properties, required, additionalProperties, minimum, maximum,
// exclusiveMinimum, items, minItems, maxItems and pattern, plus the
// annotations $schema, $id, $defs, $comment, title and description. A
// schema with any other keyword is refused when loaded, so a check the file
// asks for is never skipped unseen.
//
// Validation stops at the first violation, found in the order ajv finds its
// first error (type; $ref, const, enum, allOf, if; the number, string,
// array and object keywords), so the two name the same place.

#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>

namespace leadtime {

struct SchemaViolation {
  std::string path;     // where in the instance: "catching.trajectory[3].t_s"; empty for the whole
  std::string message;  // what is wrong: "must be a number"
  [[nodiscard]] std::string text() const { return path.empty() ? message : path + " " + message; }
};

class JsonSchema {
 public:
  // Parses and checks the schema; throws leadtime::Error naming `source`
  // and the schema's place at fault ("docs/x.json: #/$defs/ball: keyword
  // 'format' is not supported").
  JsonSchema(std::string_view text, const std::string& source);

  // The first violation of the whole schema, or nullopt.
  [[nodiscard]] std::optional<SchemaViolation> validate(const nlohmann::json& instance) const;
  // The first violation of the schema's $defs/`def`; throws leadtime::Error
  // when the schema has no such $defs entry.
  [[nodiscard]] std::optional<SchemaViolation> validate(const nlohmann::json& instance, std::string_view def) const;

  [[nodiscard]] bool has_def(std::string_view def) const noexcept;

 private:
  struct Compiled;
  std::shared_ptr<const Compiled> compiled_;
};

}  // namespace leadtime
