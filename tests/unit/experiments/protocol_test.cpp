#include "server/experiments/protocol.hpp"

#include <gtest/gtest.h>

#include <string>

#include "shared/core/error.hpp"

namespace leadtime::server::experiments {
namespace {

const std::string templates = LEADTIME_PROTOCOLS_DIR;

std::string error_of(const std::string& text) {
  try {
    (void)parse_protocol(text, "p.json");
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

const std::string minimal = R"({"format": "leadtime-protocol 1", "name": "pilot", "task": "catching",
  "launcher_pattern": "shared/data/throw-patterns/catching-window.throws", "conditions": [{"system": "A"}]})";

std::string with(const std::string& field) {
  std::string s = minimal;
  s.insert(1, field + ", ");
  return s;
}

TEST(Protocol, TheShippedTemplatesLoadWithTheThesisNumbers) {
  const auto all = load_protocol_directory(templates);
  ASSERT_EQ(all.size(), 5u);
  const Protocol& e3 = load_protocol(templates + "/experiment-3.json");
  EXPECT_EQ(e3.task, Task::catching);
  EXPECT_EQ(e3.robot, RobotKind::real);
  EXPECT_EQ(e3.instruction, Instruction::uninformed);
  ASSERT_EQ(e3.conditions.size(), 3u);
  EXPECT_EQ(e3.conditions[1].system, "B");
  // 12 unrecorded, then 3 × 12 recorded, per system; 20 to get acquainted first.
  EXPECT_EQ(e3.conditions[2].block.practice_trials, 12);
  EXPECT_EQ(e3.conditions[2].block.recorded_trials(), 36);
  ASSERT_TRUE(e3.familiarisation.has_value());
  EXPECT_EQ(e3.familiarisation->practice_trials, 20);
  EXPECT_EQ(e3.trials_per_subject(), 20 + 3 * 48);
  EXPECT_EQ(e3.recorded_trials_per_subject(), 108);

  const Protocol& e4 = load_protocol(templates + "/experiment-4.json");
  EXPECT_EQ(e4.instruction, Instruction::informed);
  EXPECT_EQ(e4.conditions.size(), 2u);

  const Protocol& e1 = load_protocol(templates + "/experiment-1.json");
  EXPECT_EQ(e1.balls, BallSource::recorded);
  EXPECT_EQ(e1.arm_dynamics, ArmDynamics::unlimited);
  EXPECT_TRUE(e1.redo_missed);
  EXPECT_FALSE(e1.counterbalance);
  EXPECT_EQ(e1.recorded_trials_per_subject(), 105);  // five series of 21

  const Protocol& e2 = load_protocol(templates + "/experiment-2.json");
  ASSERT_EQ(e2.conditions.size(), 2u);
  EXPECT_EQ(e2.conditions[1].label(), "A/xr");
  EXPECT_EQ(e2.conditions[1].block.trials_per_set, 7);
  EXPECT_EQ(e2.conditions[0].block.recorded_trials(), 21);

  const Protocol& d = load_protocol(templates + "/driving-course.json");
  EXPECT_EQ(d.task, Task::driving);
  EXPECT_EQ(d.course_map, "shared/data/maps/slalom.map");
  EXPECT_EQ(d.conditions[0].system, "forces");
  EXPECT_DOUBLE_EQ(d.course_time_limit_s, 180.0);
}

TEST(Protocol, ACourseTimeLimitIsForDrivingAndWithinItsRange) {
  const std::string driving = R"({"format": "leadtime-protocol 1", "name": "d", "task": "driving",
    "course_map": "shared/data/maps/slalom.map", "conditions": [{"system": "forces"}]})";
  const auto limit = [&](const std::string& value) {
    std::string s = driving;
    s.insert(1, "\"course_time_limit_s\": " + value + ", ");
    return s;
  };
  EXPECT_DOUBLE_EQ(parse_protocol(limit("60"), "p.json").course_time_limit_s, 60.0);
  EXPECT_NE(error_of(limit("2")).find("field 'course_time_limit_s'"), std::string::npos) << error_of(limit("2"));
  EXPECT_NE(error_of(limit("\"long\"")).find("field 'course_time_limit_s'"), std::string::npos);
  EXPECT_NE(error_of(with(R"("course_time_limit_s": 60)")).find("field 'course_time_limit_s' is for driving protocols"),
            std::string::npos)
      << error_of(with(R"("course_time_limit_s": 60)"));
}

TEST(Protocol, DefaultsFillEachConditionAndAConditionMayOverride) {
  const Protocol p = parse_protocol(
      R"({"format": "leadtime-protocol 1", "name": "x", "task": "catching", "launcher_pattern": "p.throws",
          "defaults": {"practice_trials": 4, "recorded_sets": 2, "trials_per_set": 5},
          "conditions": [{"system": "A"}, {"system": "C", "trials_per_set": 3}]})",
      "x.json");
  EXPECT_EQ(p.conditions[0].block.trials(), 14);
  EXPECT_EQ(p.conditions[1].block.trials(), 10);
  EXPECT_EQ(p.virtual_delay_ms, 100.0);
  EXPECT_TRUE(p.counterbalance);
  // A trial the server stopped under is run again unless the protocol says otherwise.
  EXPECT_TRUE(p.redo_interrupted_trials);
  EXPECT_FALSE(parse_protocol(with(R"("redo_interrupted_trials": false)"), "p.json").redo_interrupted_trials);
  EXPECT_NE(error_of(with(R"("redo_interrupted_trials": "no")"))
                .find("field 'redo_interrupted_trials' must be true or false"),
            std::string::npos)
      << error_of(with(R"("redo_interrupted_trials": "no")"));
  EXPECT_EQ(protocol_json(p).at("redo_interrupted_trials"), true);
}

TEST(Protocol, AStudyAsksForIdentityAndConsentUnlessItsProtocolIsAnonymous) {
  const Protocol p = parse_protocol(minimal, "p.json");
  EXPECT_FALSE(p.anonymous);
  EXPECT_EQ(protocol_json(p).at("anonymous"), false);
  const Protocol anonymous = parse_protocol(with(R"("anonymous": true)"), "p.json");
  EXPECT_TRUE(anonymous.anonymous);
  EXPECT_EQ(protocol_json(anonymous).at("anonymous"), true);
  // What a study stores reads back the same.
  EXPECT_TRUE(parse_protocol(protocol_json(anonymous).dump(), "stored").anonymous);
  EXPECT_NE(error_of(with(R"("anonymous": "yes")")).find("field 'anonymous' must be true or false"), std::string::npos)
      << error_of(with(R"("anonymous": "yes")"));
}

TEST(Protocol, EveryFaultIsNamedWithTheFileAndTheField) {
  EXPECT_NE(error_of("{").find("p.json: not valid JSON"), std::string::npos);
  EXPECT_NE(error_of(R"({"name": "x"})").find("field 'format' is required"), std::string::npos);
  EXPECT_NE(error_of(with(R"("virtual_delay_ms": 1e400)")).find("not valid JSON"), std::string::npos);
  std::string bad = minimal;
  bad.replace(bad.find("leadtime-protocol 1"), 19, "leadtime-protocol 9");
  EXPECT_NE(error_of(bad).find("field 'format' must be \"leadtime-protocol 1\""), std::string::npos);
  bad = minimal;
  bad.replace(bad.find("\"pilot\""), 7, "\"Pilot Study\"");
  EXPECT_NE(error_of(bad).find("field 'name' must be 1–64 of a–z"), std::string::npos);
  bad = minimal;
  bad.replace(bad.find("\"A\""), 3, "\"E\"");
  EXPECT_NE(error_of(bad).find("conditions[0]: field 'system' \"E\" is not a catching system (A, B, C, D, automatic)"),
            std::string::npos)
      << error_of(bad);
  EXPECT_NE(error_of(with(R"("robot": "android")")).find("field 'robot' must be one of \"simulated\", \"real\""),
            std::string::npos);
  EXPECT_NE(error_of(with(R"("colour": "red")")).find("unknown field 'colour'"), std::string::npos)
      << error_of(with(R"("colour": "red")"));
  EXPECT_NE(error_of(with(R"("balls": "recorded")")).find("field 'recorded_balls' is required"), std::string::npos);
  EXPECT_NE(error_of(with(R"("balls": "recorded", "recorded_balls": "r.csv", "robot": "real")")).find("field 'balls' recorded balls need the simulated robot"),
            std::string::npos);
  EXPECT_NE(error_of(with(R"("course_map": "shared/data/maps/slalom.map")")).find("field 'course_map' is for driving"), std::string::npos);
  EXPECT_NE(error_of(with(R"("link_emulation": "delay=fast")")).find("field 'link_emulation' is not a link profile"),
            std::string::npos)
      << error_of(with(R"("link_emulation": "delay=fast")"));
  bad = minimal;
  bad.replace(bad.find("[{\"system\": \"A\"}]"), 17, "[{\"system\": \"A\"}, {\"system\": \"A\"}]");
  EXPECT_NE(error_of(bad).find("lists A twice"), std::string::npos) << error_of(bad);
  bad = minimal;
  bad.replace(bad.find("[{\"system\": \"A\"}]"), 17, "[{\"system\": \"A\", \"practice_trials\": 0, \"recorded_sets\": 0}]");
  EXPECT_NE(error_of(bad).find("without a single trial"), std::string::npos) << error_of(bad);
  bad = minimal;
  bad.replace(bad.find("[{\"system\": \"A\"}]"), 17, "[]");
  EXPECT_NE(error_of(bad).find("field 'conditions' is required"), std::string::npos);
  EXPECT_NE(error_of(R"({"format": "leadtime-protocol 1", "name": "d", "task": "driving", "conditions": [{"system": "forces"}]})")
                .find("field 'course_map' is required"),
            std::string::npos);
  EXPECT_NE(error_of(with(R"("defaults": {"trials_per_set": 0})")).find("defaults: field 'trials_per_set' must be a whole number from 1"),
            std::string::npos)
      << error_of(with(R"("defaults": {"trials_per_set": 0})"));
}

TEST(Protocol, AMissingFileIsNamed) {
  try {
    (void)load_protocol("/nonexistent/p.json");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/p.json"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace leadtime::server::experiments
