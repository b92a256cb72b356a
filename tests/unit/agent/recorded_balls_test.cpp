#include "robot_agent/catching/recorded_balls.hpp"

#include <gtest/gtest.h>

#include <string>

#include "shared/core/error.hpp"

namespace leadtime::agent {
namespace {

const std::string two_throws =
    "# recorded at 50 Hz\n"
    "throw,t_s,x_m,y_m,z_m\n"
    "1,0.000,4.70,0.00,1.15\n"
    "1,0.020,4.59,-0.01,1.23\r\n"
    "1,0.040,4.48,-0.01,1.31\n"
    "\n"
    "2,0,4.71,0.01,1.16\n"
    "2,0.02,4.60,0.02,1.24\n";

std::string refusal(const std::string& text) {
  try {
    (void)parse_recorded_balls(text, "b.csv");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(RecordedBalls, ReadsThrowsAndPlaysEachPointWhenItsTimeComes) {
  const auto throws = parse_recorded_balls(two_throws, "b.csv");
  ASSERT_EQ(throws.size(), 2u);
  EXPECT_EQ(throws[0].number, 1);
  ASSERT_EQ(throws[0].points.size(), 3u);
  EXPECT_DOUBLE_EQ(throws[0].points[1].t_s, 0.02);
  EXPECT_DOUBLE_EQ(throws[0].points[2].position_m.z(), 1.31);
  RecordedThrowPlayer player(throws[0]);
  EXPECT_EQ(player.due(0.0).size(), 1u);
  EXPECT_EQ(player.due(0.01).size(), 0u);
  const auto next = player.due(0.05);
  ASSERT_EQ(next.size(), 2u);
  EXPECT_DOUBLE_EQ(next[0].t_s, 0.02);
  EXPECT_TRUE(player.finished());
  EXPECT_EQ(player.due(1.0).size(), 0u);
}

TEST(RecordedBalls, EveryFaultNamesFileLineAndReason) {
  const std::string h = "throw,t_s,x_m,y_m,z_m\n";
  EXPECT_EQ(refusal(""), "b.csv:1: no header: expected 'throw,t_s,x_m,y_m,z_m'");
  EXPECT_EQ(refusal("t,x\n"), "b.csv:1: expected the header 'throw,t_s,x_m,y_m,z_m'");
  EXPECT_EQ(refusal(h), "b.csv:1: no measurements");
  EXPECT_EQ(refusal(h + "1,0,4.7,0\n"), "b.csv:2: missing z_m");
  EXPECT_EQ(refusal(h + "1,0,4.7,0,1.1,9\n"), "b.csv:2: more than 5 columns");
  EXPECT_EQ(refusal(h + "1,0,4.7,nan,1.1\n"), "b.csv:2: y_m 'nan' is not a finite number");
  EXPECT_EQ(refusal(h + "1,0,4.7,,1.1\n"), "b.csv:2: y_m '' is not a finite number");
  EXPECT_EQ(refusal(h + "1.5,0,4.7,0,1.1\n"), "b.csv:2: throw must be a whole number ≥ 1");
  EXPECT_EQ(refusal(h + "0,0,4.7,0,1.1\n"), "b.csv:2: throw must be a whole number ≥ 1");
  EXPECT_EQ(refusal(h + "1,0,400,0,1.1\n"), "b.csv:2: x_m is more than 100 m from the room");
  EXPECT_EQ(refusal(h + "1,0.1,4.7,0,1.1\n"), "b.csv:2: a throw's first row must have t_s 0");
  EXPECT_EQ(refusal(h + "1,0,4.7,0,1.1\n1,0,4.6,0,1.2\n"), "b.csv:3: t_s must rise within a throw");
  EXPECT_EQ(refusal(h + "2,0,4.7,0,1.1\n1,0,4.6,0,1.2\n"),
            "b.csv:3: throw 1 after throw 2 (each throw's rows together, in order)");
  EXPECT_THROW((void)load_recorded_balls("/nonexistent/balls.csv"), Error);
}

}  // namespace
}  // namespace leadtime::agent
