#include "shared/core/json_schema.hpp"

#include <gtest/gtest.h>

#include <string>

#include "shared/core/error.hpp"

namespace leadtime {
namespace {

using nlohmann::json;

// "path message" of the first violation, or "(valid)".
std::string verdict(const JsonSchema& schema, const json& instance) {
  const auto v = schema.validate(instance);
  return v ? v->text() : "(valid)";
}

std::string load_error(const std::string& text) {
  try {
    (void)JsonSchema(text, "test.json");
  } catch (const Error& e) {
    return e.what();
  }
  return "(loaded)";
}

const char* const draft = R"("$schema": "https://json-schema.org/draft/2020-12/schema")";

TEST(JsonSchema, TypesIncludingWholeNumbersWrittenWithAPoint) {
  const JsonSchema s(R"({"type": "object", "properties": {
      "n": {"type": "integer"}, "x": {"type": "number"}, "s": {"type": "string"}, "b": {"type": "boolean"},
      "o": {"type": ["object", "null"]}, "a": {"type": "array"}}})",
                     "t");
  EXPECT_EQ(verdict(s, json::parse(R"({"n": 3, "x": 2.5, "s": "", "b": false, "o": null, "a": []})")), "(valid)");
  EXPECT_EQ(verdict(s, json::parse(R"({"n": 3.0})")), "(valid)");
  EXPECT_EQ(verdict(s, json::parse(R"({"n": 3.5})")), "n must be a whole number");
  EXPECT_EQ(verdict(s, json::parse(R"({"x": "1"})")), "x must be a number");
  EXPECT_EQ(verdict(s, json::parse(R"({"s": 1})")), "s must be a string");
  EXPECT_EQ(verdict(s, json::parse(R"({"b": 0})")), "b must be true or false");
  EXPECT_EQ(verdict(s, json::parse(R"({"o": []})")), "o must be an object or null");
  EXPECT_EQ(verdict(s, json::parse(R"({"a": {}})")), "a must be an array");
  EXPECT_EQ(verdict(s, json::parse("[]")), "must be an object");
}

TEST(JsonSchema, EnumConstRangesAndPatterns) {
  const JsonSchema s(R"({"properties": {
      "mode": {"enum": ["arc", "spin"]}, "v": {"const": 2},
      "room": {"type": "number", "minimum": -1000, "maximum": 1000},
      "t": {"type": "number", "minimum": 0, "maximum": 60},
      "depth": {"type": "number", "exclusiveMinimum": 0, "maximum": 10},
      "count": {"type": "integer", "minimum": 0},
      "u32": {"type": "integer", "minimum": 0, "maximum": 4294967295},
      "label": {"type": "string", "pattern": "^[a-z]{1,3}$"}, "stamp": {"pattern": "^[0-9]+$"}}})",
                     "t");
  EXPECT_EQ(
      verdict(
          s,
          json::parse(
              R"({"mode": "spin", "v": 2.0, "room": -1000, "t": 60, "depth": 10, "count": 0, "u32": 4294967295, "label": "abc"})")),
      "(valid)");
  EXPECT_EQ(verdict(s, json{{"mode", "hover"}}), R"(mode must be one of "arc", "spin")");
  EXPECT_EQ(verdict(s, json{{"v", 3}}), "v must be 2");
  EXPECT_EQ(verdict(s, json{{"room", 1000.5}}), "room must be finite, within ±1000");
  EXPECT_EQ(verdict(s, json{{"t", -0.1}}), "t must be finite, from 0 to 60");
  EXPECT_EQ(verdict(s, json{{"depth", 0}}), "depth must be finite, > 0 and ≤ 10");
  EXPECT_EQ(verdict(s, json{{"count", -1}}), "count must be a whole number ≥ 0");
  EXPECT_EQ(verdict(s, json{{"u32", 4294967296LL}}), "u32 must be a whole number from 0 to 4294967295");
  EXPECT_EQ(verdict(s, json{{"label", "abcd"}}), "label must match ^[a-z]{1,3}$");
  // A pattern is for strings: a number is not refused by it.
  EXPECT_EQ(verdict(s, json{{"stamp", 12}}), "(valid)");
  EXPECT_EQ(verdict(s, json{{"stamp", "12a"}}), "stamp must match ^[0-9]+$");
}

TEST(JsonSchema, ObjectsArraysAndThePathToTheFieldAtFault) {
  const JsonSchema s(R"({"type": "object", "required": ["points"], "additionalProperties": false, "properties": {
      "points": {"type": "array", "maxItems": 3, "items": {"type": "array", "minItems": 2, "maxItems": 2, "items": {"type": "number"}}},
      "tags": {"type": "object", "additionalProperties": {"type": "integer"}}}})",
                     "t");
  EXPECT_EQ(verdict(s, json::parse(R"({"points": [[0, 1], [2, 3]], "tags": {"a": 1}})")), "(valid)");
  EXPECT_EQ(verdict(s, json::object()), "points is required");
  EXPECT_EQ(verdict(s, json::parse(R"({"points": [], "colour": 1})")), "colour is not allowed here");
  EXPECT_EQ(verdict(s, json::parse(R"({"points": [[0, 1], [2, 3], [4, 5], [6, 7]]})")),
            "points must have at most 3 items");
  EXPECT_EQ(verdict(s, json::parse(R"({"points": [[0, 1], [2]]})")), "points[1] must be an array of 2 items");
  EXPECT_EQ(verdict(s, json::parse(R"({"points": [[0, 1], [2, "y"]]})")), "points[1][1] must be a number");
  EXPECT_EQ(verdict(s, json::parse(R"({"points": [], "tags": {"a": 1, "b": 1.5}})")), "tags.b must be a whole number");
}

TEST(JsonSchema, RefsToDefsAndConditionals) {
  const JsonSchema s(std::string("{") + draft + R"(, "$ref": "#/$defs/shape", "$defs": {
      "positive": {"type": "number", "exclusiveMinimum": 0},
      "shape": {"type": "object", "required": ["kind"], "properties": {"kind": {"enum": ["circle", "square"]}},
        "allOf": [{"if": {"properties": {"kind": {"const": "circle"}}}, "then": {"required": ["radius"], "properties": {"radius": {"$ref": "#/$defs/positive"}}},
                   "else": {"required": ["side"]}}]},
      "list": {"type": "array", "items": {"$ref": "#/$defs/shape"}}}})",
                     "t");
  EXPECT_EQ(verdict(s, json{{"kind", "circle"}, {"radius", 1}}), "(valid)");
  EXPECT_EQ(verdict(s, json{{"kind", "square"}, {"side", 1}}), "(valid)");
  EXPECT_EQ(verdict(s, json{{"kind", "circle"}}), "radius is required");
  EXPECT_EQ(verdict(s, json{{"kind", "circle"}, {"radius", 0}}), "radius must be finite, > 0");
  EXPECT_EQ(verdict(s, json{{"kind", "square"}}), "side is required");
  ASSERT_TRUE(s.has_def("list"));
  EXPECT_FALSE(s.has_def("lists"));
  const auto v =
      s.validate(json::parse(R"([{"kind": "circle", "radius": 2}, {"kind": "circle", "radius": -2}])"), "list");
  ASSERT_TRUE(v);
  EXPECT_EQ(v->path, "[1].radius");
  EXPECT_EQ(v->message, "must be finite, > 0");
  EXPECT_THROW((void)s.validate(json::array(), "lists"), Error);
}

// The first violation is the one ajv reports first: the type before the
// rest, a missing property before a bad one, properties in the schema's order.
TEST(JsonSchema, TheFirstViolationIsFoundInAjvsOrder) {
  const JsonSchema s(R"({"type": "object", "required": ["a", "b"], "properties": {
      "z": {"type": "number"}, "a": {"type": "string", "enum": ["x", "y"]}, "b": {"type": "number"}}})",
                     "t");
  EXPECT_EQ(verdict(s, json{{"a", 3}, {"b", 1}}), "a must be a string");
  EXPECT_EQ(verdict(s, json{{"a", "q"}, {"b", 1}}), R"(a must be one of "x", "y")");
  EXPECT_EQ(verdict(s, json{{"a", 3}}), "b is required");
  // "z" comes first in the schema, though the instance's keys are sorted.
  EXPECT_EQ(verdict(s, json{{"a", "x"}, {"b", "1"}, {"z", "1"}}), "z must be a number");
}

TEST(JsonSchema, RefusesASchemaWithAKeywordItDoesNotImplement) {
  EXPECT_EQ(
      load_error(R"({"type": "string", "format": "date-time"})"),
      "test.json: #/format: keyword 'format' is not supported (shared/core/json_schema.hpp lists those that are)");
  EXPECT_EQ(load_error(R"({"$defs": {"unused": {"oneOf": [{"type": "string"}]}}})"),
            "test.json: #/$defs/unused/oneOf: keyword 'oneOf' is not supported (shared/core/json_schema.hpp lists "
            "those that are)");
  EXPECT_NE(load_error(R"({"type": "array", "prefixItems": [{"type": "number"}]})")
                .find("#/prefixItems: keyword 'prefixItems' is not supported"),
            std::string::npos);
  EXPECT_NE(
      load_error(R"({"properties": {"a": {"propertys": {}}}})").find("#/properties/a/propertys: keyword 'propertys'"),
      std::string::npos);
  EXPECT_NE(load_error(R"({"$schema": "http://json-schema.org/draft-07/schema#"})")
                .find("#/$schema: this validator reads draft 2020-12"),
            std::string::npos);
  EXPECT_NE(load_error(R"({"$ref": "other.json#/x"})").find("#/$ref: must be a reference within this document"),
            std::string::npos);
  EXPECT_NE(
      load_error(R"({"$ref": "#/$defs/missing"})").find("$ref '#/$defs/missing' names no schema of this document"),
      std::string::npos);
  EXPECT_NE(load_error(R"({"type": "text"})").find("#/type: must name a JSON Schema type"), std::string::npos);
  EXPECT_NE(load_error(R"({"minItems": -1})").find("#/minItems: must be a whole number ≥ 0"), std::string::npos);
  EXPECT_NE(load_error(R"({"pattern": "("})").find("#/pattern: is not a regular expression"), std::string::npos);
  EXPECT_NE(load_error(R"({"then": {}})").find("'then' and 'else' need an 'if'"), std::string::npos);
  EXPECT_EQ(load_error("{"), "test.json: not valid JSON");
  EXPECT_EQ(load_error("[]"), "test.json: a schema document must be a JSON object");
  EXPECT_EQ(
      load_error(std::string("{") + draft + R"(, "title": "t", "description": "d", "$comment": "c", "$id": "x"})"),
      "(loaded)");
}

}  // namespace
}  // namespace leadtime
