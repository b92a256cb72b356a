#include "robot_agent/catching/launcher.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "shared/core/error.hpp"

namespace leadtime::agent {
namespace {

const std::filesystem::path patterns_dir = LEADTIME_PATTERNS_DIR;
constexpr double can_plane_x_m = 0.45;  // the can's plane at home (shared/models/arm_kinematics.cpp)
const Eigen::Vector2d window_centre(-0.10, 1.35);  // (y, z) of the 60×60 cm catching window

// Where a ball crosses the can's plane, flying with drag.
std::optional<Eigen::Vector3d> crossing(const models::BallState& launch) {
  const models::BallisticsParams ballistics;
  models::BallState s = launch;
  for (int i = 0; i < 3000; ++i) {
    const models::BallState next = models::ballistic_step(ballistics, s, 0.001);
    if (next.position_m.x() <= can_plane_x_m) {
      const double f = (s.position_m.x() - can_plane_x_m) / (s.position_m.x() - next.position_m.x());
      return s.position_m + f * (next.position_m - s.position_m);
    }
    s = next;
  }
  return std::nullopt;
}

std::string refusal(const std::string& text) {
  try {
    (void)parse_throw_pattern(text, "t.throws", LauncherParams{});
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(Launcher, TheShippedPatternAimsEveryThrowIntoTheCatchingWindow) {
  const auto pattern = load_throw_pattern(patterns_dir / "catching-window.throws", LauncherParams{});
  ASSERT_EQ(pattern.size(), 18u);
  const Launcher launcher(LauncherParams{}, 1);
  for (const LauncherSetting& s : pattern) {
    const auto hit = crossing(launcher.exact(s));
    ASSERT_TRUE(hit.has_value()) << "line " << s.line;
    EXPECT_LE(std::abs(hit->y() - window_centre.x()), 0.2 + 1e-3) << "line " << s.line;
    EXPECT_LE(std::abs(hit->z() - window_centre.y()), 0.2 + 1e-3) << "line " << s.line;
  }
}

// The thesis's launcher put balls within about ±10 cm of the aim point.
TEST(Launcher, ScatterPutsNineteenOfTwentyBallsWithinTenCentimetres) {
  Launcher launcher(LauncherParams{}, 42);
  const LauncherSetting aim{1.35, 34.0, 7.2, 0};
  const Eigen::Vector3d exact = *crossing(launcher.exact(aim));
  std::vector<double> miss;
  for (int i = 0; i < 2000; ++i) miss.push_back((*crossing(launcher.fire(aim)) - exact).norm());
  std::sort(miss.begin(), miss.end());
  std::cout << "[ figures ] launcher scatter at the can's plane: median " << miss[1000] * 100 << " cm, p95 "
            << miss[1900] * 100 << " cm\n";
  EXPECT_GT(miss[1000], 0.02);  // a real machine's scatter, not none
  EXPECT_LT(miss[1900], 0.10);
  EXPECT_GT(miss[1900], 0.06);
}

TEST(Launcher, TheExactThrowLeavesTheMuzzleAtTheSetSpeedAndAngles) {
  const Launcher launcher(LauncherParams{}, 1);
  const models::BallState b = launcher.exact({0.0, 30.0, 8.0, 0});
  EXPECT_EQ(b.position_m, LauncherParams{}.muzzle_m);
  EXPECT_NEAR(b.velocity_mps.norm(), 8.0, 1e-12);
  EXPECT_NEAR(b.velocity_mps.x(), -8.0 * std::cos(M_PI / 6), 1e-12);  // towards the arm
  EXPECT_NEAR(b.velocity_mps.y(), 0.0, 1e-12);
  EXPECT_NEAR(b.velocity_mps.z(), 4.0, 1e-12);
  EXPECT_LT(launcher.exact({10.0, 30.0, 8.0, 0}).velocity_mps.y(), 0.0);  // pan left, seen from the launcher
}

TEST(Launcher, PatternLinesOutOfRangeOrMalformedAreRefusedWithFileAndLine) {
  const std::string head = "leadtime-throws 1\n# c\n";
  EXPECT_EQ(refusal(head + "throw 0 30 7\n"), "");
  EXPECT_EQ(refusal(""), "t.throws:1: expected 'leadtime-throws 1' on the first line: this is not a throw pattern");
  EXPECT_EQ(refusal("leadtime-throws 2\n"),
            "t.throws:1: expected 'leadtime-throws 1' on the first line: this is not a throw pattern");
  EXPECT_EQ(refusal(head), "t.throws:2: the pattern has no throw lines");
  EXPECT_EQ(refusal(head + "toss 0 30 7\n"), "t.throws:3: unknown keyword 'toss' (expected throw)");
  EXPECT_EQ(refusal(head + "throw 0 30\n"), "t.throws:3: throw: missing speed_mps");
  EXPECT_EQ(refusal(head + "throw\n"), "t.throws:3: throw: missing pan_deg");
  EXPECT_EQ(refusal(head + "throw 0 30 7 8\n"), "t.throws:3: throw: unexpected '8' after speed_mps");
  EXPECT_EQ(refusal(head + "throw 0 thirty 7\n"), "t.throws:3: throw: tilt_deg 'thirty' is not a finite number");
  EXPECT_EQ(refusal(head + "throw nan 30 7\n"), "t.throws:3: throw: pan_deg 'nan' is not a finite number");
  EXPECT_EQ(refusal(head + "throw 0 30 7\nthrow 25 30 7\n"),
            "t.throws:4: throw: pan_deg 25 is outside the launcher's ±20°");
  EXPECT_EQ(refusal(head + "throw 0 70 7\n"), "t.throws:3: throw: tilt_deg 70 is outside the launcher's 0…60°");
  EXPECT_EQ(refusal(head + "throw 0 -5 7\n"), "t.throws:3: throw: tilt_deg -5 is outside the launcher's 0…60°");
  EXPECT_EQ(refusal(head + "throw 0 30 15.5\n"),
            "t.throws:3: throw: speed_mps 15.5 is outside the launcher's 3…12 m/s");
  EXPECT_THROW((void)load_throw_pattern(patterns_dir / "missing.throws", LauncherParams{}), Error);
}

TEST(Launcher, BadLauncherParametersAreRefused) {
  LauncherParams p;
  p.min_speed_mps = 12.0;
  EXPECT_THROW(Launcher(p, 1), Error);
  p = LauncherParams{};
  p.speed_sigma_fraction = -0.1;
  EXPECT_THROW(Launcher(p, 1), Error);
}

}  // namespace
}  // namespace leadtime::agent
