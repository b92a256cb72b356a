#include "server/experiments/protocol_display.hpp"

#include <gtest/gtest.h>

#include <string>

#include "server/experiments/protocol.hpp"
#include "shared/core/error.hpp"

namespace leadtime::server::experiments {
namespace {

const std::string display_templates = LEADTIME_PROTOCOLS_DIR;

// A catching protocol (or driving, `task`) with `display` as its display block.
std::string display_protocol(const std::string& display, const std::string& instruction = "uninformed",
                             bool driving = false) {
  const std::string source = driving ? R"("task": "driving", "course_map": "shared/data/maps/slalom.map", "conditions": [{"system": "forces"}])"
                                     : R"("task": "catching", "launcher_pattern": "p.throws", "conditions": [{"system": "A"}])";
  return R"({"format": "leadtime-protocol 1", "name": "pilot", "instruction": ")" + instruction + R"(", )" + source +
         (display.empty() ? "" : R"(, "display": )" + display) + "}";
}

std::string display_error(const std::string& text) {
  try {
    (void)parse_protocol(text, "p.json");
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(ProtocolDisplay, WithoutABlockTheSubjectSeesWhatTheThesissSubjectsSaw) {
  const Protocol p = parse_protocol(display_protocol(""), "p.json");
  EXPECT_TRUE(p.display.scene);
  EXPECT_TRUE(p.display.ball);
  EXPECT_TRUE(p.display.trajectory);
  EXPECT_TRUE(p.display.funnel);
  EXPECT_TRUE(p.display.home_marker);
  EXPECT_TRUE(p.display.cues);
  EXPECT_NE(p.display.instructions.find("home position"), std::string::npos) << p.display.instructions;
  EXPECT_NE(p.display.instructions.find("Ready"), std::string::npos) << p.display.instructions;
}

TEST(ProtocolDisplay, EachFieldIsReadAndWrittenBackTheSame) {
  const Protocol p = parse_protocol(
      display_protocol(R"({"funnel": false, "trajectory": false, "cues": false, "instructions": "Catch the balls."})"), "p.json");
  EXPECT_FALSE(p.display.funnel);
  EXPECT_FALSE(p.display.trajectory);
  EXPECT_FALSE(p.display.cues);
  EXPECT_TRUE(p.display.ball);
  EXPECT_EQ(p.display.instructions, "Catch the balls.");
  const auto j = protocol_json(p);
  ASSERT_TRUE(j.contains("display"));
  EXPECT_EQ(j["display"].size(), 7u);
  EXPECT_EQ(j["display"]["funnel"], false);
  EXPECT_EQ(j["display"]["instructions"], "Catch the balls.");
  // As a study stores it and reads it back.
  const Protocol again = parse_protocol(j.dump(), "stored");
  EXPECT_EQ(protocol_json(again)["display"], j["display"]);
  // The console's view: the same without the instructions, which come in their own field.
  const auto view = display_view(p.display, p.task);
  EXPECT_EQ(view.size(), 6u);
  EXPECT_FALSE(view.contains("instructions"));
}

TEST(ProtocolDisplay, ADrivingProtocolHasNoCatchingFields) {
  const Protocol p = parse_protocol(display_protocol("", "uninformed", true), "p.json");
  const auto j = protocol_json(p)["display"];
  EXPECT_EQ(j.size(), 3u) << j.dump();  // scene, cues, instructions
  EXPECT_NE(p.display.instructions.find("start"), std::string::npos) << p.display.instructions;
  EXPECT_EQ(display_error(display_protocol(R"({"funnel": false})", "uninformed", true)),
            "p.json: display: field 'funnel' is for catching protocols");
}

TEST(ProtocolDisplay, EveryFaultNamesTheField) {
  EXPECT_EQ(display_error(display_protocol(R"({"ball": "yes"})")), "p.json: display: field 'ball' must be true or false");
  EXPECT_EQ(display_error(display_protocol(R"({"balls": true})")), "p.json: display: unknown field 'balls'");
  EXPECT_EQ(display_error(display_protocol(R"("all")")), "p.json: field 'display' must be an object");
  EXPECT_EQ(display_error(display_protocol(R"({"instructions": "  "})")),
            "p.json: display: field 'instructions' must say something (leave the field out for the default)");
  EXPECT_EQ(display_error(display_protocol(R"({"instructions": 3})")).find("p.json: display: field 'instructions'"), 0u);
  EXPECT_EQ(display_error(display_protocol(R"({"instructions": ")" + std::string(4001, 'x') + R"("})"))
                .find("p.json: display: field 'instructions'"),
            0u);
}

TEST(ProtocolDisplay, AnUninformedSubjectIsNeverToldOfTheAssistance) {
  const std::string telling = R"({"instructions": "System C catches Automatically once it sees you try."})";
  EXPECT_EQ(display_error(display_protocol(telling)),
            "p.json: display: field 'instructions' mention \"automatic\": an uninformed protocol's subjects are not "
            "told of automatic catching or assistance");
  EXPECT_NE(display_error(display_protocol(R"({"instructions": "The system assists you."})")), "(no error)");
  // Informed subjects are told.
  EXPECT_EQ(parse_protocol(display_protocol(telling, "informed"), "p.json").display.instructions,
            "System C catches Automatically once it sees you try.");
}

TEST(ProtocolDisplay, EachShippedProtocolInstructsItsSubjects) {
  for (const Protocol& p : load_protocol_directory(display_templates)) {
    SCOPED_TRACE(p.name);
    EXPECT_GE(p.display.instructions.size(), 80u);
    EXPECT_NE(p.display.instructions.find("Ready"), std::string::npos);
    const bool informed = p.instruction == Instruction::informed;
    // Only Experiment 4's subjects are told how the systems work (thesis §4.7).
    EXPECT_EQ(informed, p.name == "experiment-4");
    EXPECT_EQ(p.display.instructions.find("take over") != std::string::npos, informed);
  }
}

}  // namespace
}  // namespace leadtime::server::experiments
