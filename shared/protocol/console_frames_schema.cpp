#include "shared/protocol/console_frames_schema.hpp"

#include "shared/protocol/console_frames_schema_json.hpp"

namespace leadtime::console_wire {

const JsonSchema& console_frames_schema() {
  static const JsonSchema schema(console_frames_schema_json, "docs/console-frames.schema.json");
  return schema;
}

}  // namespace leadtime::console_wire
