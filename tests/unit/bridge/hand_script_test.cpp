#include "web/bridge/hand_script.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <functional>

#include "shared/core/error.hpp"

namespace leadtime::bridge {
namespace {

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(SimHandScript, EveryBuiltInScriptLoads) {
  for (const auto& name : HandScript::builtin_names()) {
    const HandScript s = HandScript::builtin(name);
    EXPECT_EQ(s.name(), name);
    EXPECT_FALSE(s.waypoints().empty());
    for (double t = 0.0; t < 30.0; t += 0.01) {
      const AnchorSample a = s.at(t);
      EXPECT_LE(a.position_m.cwiseAbs().maxCoeff(), 0.05 + 1e-12) << name << " stays well inside the workspace";
      EXPECT_TRUE(a.velocity_mps.allFinite());
    }
  }
}

TEST(SimHandScript, AnUnknownNameListsTheBuiltIns) {
  const std::string e = error_of([] { (void)HandScript::builtin("drive-circle"); });
  EXPECT_NE(e.find("drive-circle"), std::string::npos) << e;
  EXPECT_NE(e.find("drive-square, push-forward, catch-reach, idle"), std::string::npos) << e;
}

TEST(SimHandScript, MovesAreMinimumJerk) {
  const HandScript push = HandScript::builtin("push-forward");  // 4 cm in y over 1 s
  EXPECT_EQ(push.at(0.0).position_m, Eigen::Vector3d::Zero());
  EXPECT_NEAR(push.at(0.5).position_m.y(), 0.02, 1e-15);
  EXPECT_NEAR(push.at(0.5).velocity_mps.y(), 1.875 * 0.04, 1e-12) << "peak speed 15/8 of the mean";
  // s(0.25) = 10/64 − 15/256 + 6/1024
  EXPECT_NEAR(push.at(0.25).position_m.y(), 0.04 * (10.0 / 64 - 15.0 / 256 + 6.0 / 1024), 1e-15);
  EXPECT_EQ(push.at(1.0).position_m.y(), 0.04);
  EXPECT_EQ(push.at(7.0).velocity_mps, Eigen::Vector3d::Zero()) << "held at the end";
  // The velocity is the position's derivative.
  const double h = 1e-6;
  for (const double t : {0.1, 0.37, 0.8}) {
    const double numeric = (push.at(t + h).position_m.y() - push.at(t - h).position_m.y()) / (2 * h);
    EXPECT_NEAR(push.at(t).velocity_mps.y(), numeric, 1e-8);
  }
}

TEST(SimHandScript, LoopingScriptsWrap) {
  const HandScript square = HandScript::builtin("drive-square");
  ASSERT_TRUE(square.loops());
  EXPECT_DOUBLE_EQ(square.waypoints().back().time_s, 22.0);
  for (const double t : {0.5, 3.2, 4.25, 17.9}) {
    EXPECT_NEAR((square.at(t + 22.0).position_m - square.at(t).position_m).norm(), 0.0, 1e-12) << t;
    EXPECT_NEAR((square.at(t + 44.0).velocity_mps - square.at(t).velocity_mps).norm(), 0.0, 1e-9) << t;
  }
  EXPECT_NEAR(square.at(2.0).position_m.y(), 0.03, 1e-15) << "driving straight";
  EXPECT_NEAR(square.at(4.75).position_m.x(), 0.02, 1e-15) << "turning right";
}

TEST(SimHandScript, ParsesWaypointText) {
  const HandScript s = HandScript::parse(
      "# t x y z\n"
      "0   0 0 0\n"
      "\n"
      "1.0 0.01 0.02 -0.03   # reach\n"
      "  2.5 0 0 0\r\n",
      "reach.txt");
  ASSERT_EQ(s.waypoints().size(), 3u);
  EXPECT_FALSE(s.loops());
  EXPECT_EQ(s.waypoints()[1].position_m, Eigen::Vector3d(0.01, 0.02, -0.03));
  EXPECT_EQ(s.waypoints()[2].time_s, 2.5);
  EXPECT_EQ(s.at(1.0).position_m.z(), -0.03);
}

TEST(SimHandScript, WaypointErrorsNameTheLine) {
  EXPECT_EQ(error_of([] { (void)HandScript::parse("0 0 0 0\n1 0 0\n", "w.txt"); }),
            "w.txt:2: expected four numbers 't x y z' (seconds, metres), got '1 0 0'");
  EXPECT_EQ(error_of([] { (void)HandScript::parse("0 0 0 0\n1 0 0 0 9\n", "w.txt"); }),
            "w.txt:2: expected four numbers 't x y z' (seconds, metres), got '1 0 0 0 9'");
  EXPECT_EQ(error_of([] { (void)HandScript::parse("0 0 0 0\n# c\n2 0 0 0\n1.5 0 0 0\n", "w.txt"); }),
            "w.txt:4: time 1.5 s is not after the previous waypoint's 2 s");
  EXPECT_EQ(error_of([] { (void)HandScript::parse("0 0 0 0\n1 0 4 0\n", "w.txt"); }),
            "w.txt:2: position is more than 1 m from the centre (positions are in metres)");
  EXPECT_EQ(error_of([] { (void)HandScript::parse("-1 0 0 0\n", "w.txt"); }), "w.txt:1: time -1 s is negative");
  EXPECT_EQ(error_of([] { (void)HandScript::parse("0 0 x 0\n", "w.txt"); }),
            "w.txt:1: expected four numbers 't x y z' (seconds, metres), got '0 0 x 0'");
  EXPECT_EQ(error_of([] { (void)HandScript::parse("# nothing\n\n", "w.txt"); }),
            "w.txt: no waypoints (expected lines of 't x y z')");
}

TEST(SimHandScript, ResolvesNamesThenFiles) {
  EXPECT_EQ(HandScript::resolve("idle", "--script").name(), "idle");
  const auto file = std::filesystem::path(::testing::TempDir()) / "leadtime_hand_script_test.txt";
  {
    std::ofstream out(file);
    out << "0 0 0 0\n0.5 0 0.01 0\n";
  }
  const HandScript s = HandScript::resolve(file.string(), "--script");
  EXPECT_EQ(s.waypoints().size(), 2u);
  EXPECT_EQ(s.name(), file.string());
  std::filesystem::remove(file);
  const std::string e = error_of([&] { (void)HandScript::resolve(file.string(), "--script"); });
  EXPECT_EQ(e, "--script '" + file.string() +
                   "': neither a built-in script (drive-square, push-forward, catch-reach, idle) nor a readable "
                   "waypoint file");
}

}  // namespace
}  // namespace leadtime::bridge
