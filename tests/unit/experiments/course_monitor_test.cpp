#include "server/experiments/course_monitor.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <vector>

#include "shared/world/collision_world.hpp"
#include "shared/world/world_map.hpp"

namespace leadtime::server::experiments {
namespace {

using std::chrono::milliseconds;
using std::chrono::nanoseconds;
using std::chrono::seconds;

constexpr double robot_radius_m = 0.25;

// A 12 m x 4 m hall, a post 1 m to the left of the straight line from the
// start to a finish line across the hall at x = 8.
const char* const course_map = R"(leadtime-map 1
room hall -1 -2  11 -2  11 2  -1 2
circle post 5 1.0 0.2
course test start 0 0 0 finish 8 -2 8 2
)";

struct Fixture {
  explicit Fixture(const char* text = course_map)
      : map(world::parse_world_map(text, "t.map")), collision(map, robot_radius_m), monitor(*map.course, collision) {}
  world::WorldMap map;
  world::CollisionWorld collision;
  CourseMonitor monitor;
};

nanoseconds at(double s) { return nanoseconds(static_cast<std::int64_t>(std::llround(s * 1e9))); }

CoursePose pose(double t_s, double x, double y, bool truth = true, std::uint32_t collisions = 0, double speed = 0.0) {
  return CoursePose{at(t_s), x, y, 0.0, speed, truth, collisions};
}

// Feeds poses every `dt` from `t0` along `where(t)` until the run ends or `t1`.
template <typename Where>
std::optional<CourseResult> drive(CourseMonitor& m, double t0, double t1, double dt, Where where, bool truth = true) {
  for (double t = t0; t <= t1 + 1e-9; t += dt) {
    const auto [x, y] = where(t);
    if (auto r = m.update(pose(t, x, y, truth), at(t))) return r;
  }
  return std::nullopt;
}

TEST(CourseMonitor, AStraightRunIsTimedFromItsFirstMotionToTheFinishLineOnTheSitesClock) {
  Fixture f;
  f.monitor.begin(at(0.0));
  // Stands 0.3 s after "go", then 1 m/s along y = 0; poses at 20 Hz.
  const auto r = drive(f.monitor, 0.0, 20.0, 0.05, [](double t) { return std::pair{std::max(0.0, t - 0.3), 0.0}; });
  ASSERT_TRUE(r.has_value());
  EXPECT_TRUE(r->completed);
  // It left when 2 cm from where it stood, at 0.32 s, and crossed x = 8 at 8.3 s.
  EXPECT_NEAR(r->departure_s, 0.32, 1e-6);
  EXPECT_NEAR(r->course_time_s, 8.3 - 0.32, 1e-6);
  // Closest: the post, 1 m off the line, less its radius and the robot's.
  EXPECT_NEAR(r->closest_m, 1.0 - 0.2 - robot_radius_m, 1e-3);
  EXPECT_EQ(r->closest_to, "post");
  EXPECT_EQ(r->collisions, 0u);
  EXPECT_NEAR(r->path_m, 8.0, 0.05 + 1e-9);  // up to the first pose past the line
  EXPECT_EQ(r->pose_source, "ground_truth");
  EXPECT_FALSE(f.monitor.running());
}

TEST(CourseMonitor, TheCrossingTimeIsInterpolatedBetweenPoses) {
  Fixture f;
  f.monitor.begin(at(0.0));
  // 0.7 m/s from the start at once, poses every 0.1 s: x = 8 between poses, at 8/0.7 s.
  const auto r = drive(f.monitor, 0.0, 20.0, 0.1, [](double t) { return std::pair{0.7 * t, 0.0}; });
  ASSERT_TRUE(r.has_value());
  EXPECT_NEAR(r->departure_s, 0.02 / 0.7, 1e-6);
  EXPECT_NEAR(r->course_time_s, (8.0 - 0.02) / 0.7, 1e-6);
}

TEST(CourseMonitor, CollisionsAreTheSitesOwnCountOverTheRun) {
  Fixture f;
  f.monitor.begin(at(0.0));
  std::optional<CourseResult> r;
  for (int i = 0; i <= 200 && !r; ++i) {
    const double t = 0.05 * i;
    // The site had counted 3 before the run; 2 more on the way.
    const std::uint32_t count = t < 2.0 ? 3 : t < 4.0 ? 4 : 5;
    r = f.monitor.update(pose(t, t, 0.0, true, count), at(t));
  }
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->collisions, 2u);
}

TEST(CourseMonitor, MeasuredPosesCountEachContactWithTheGrownMapOnce) {
  Fixture f;
  f.monitor.begin(at(0.0));
  // Through the post twice: y = 1 from x 4.6 to 5.4, out to y = 0 and back in, then on to the finish.
  const auto where = [](double t) {
    const double x = t;
    const bool into_post = (x > 4.4 && x < 4.9) || (x > 5.1 && x < 5.6);
    return std::pair{x, into_post ? 1.0 : 0.0};
  };
  const auto r = drive(f.monitor, 0.0, 20.0, 0.01, where, false);
  ASSERT_TRUE(r.has_value());
  EXPECT_TRUE(r->completed);
  EXPECT_EQ(r->collisions, 2u);
  // Deepest 0.10–0.11 m from the post's centre (the last pose before x = 4.9): 0.2 + 0.25 − 0.11 deep.
  EXPECT_LT(r->closest_m, -0.33);
  EXPECT_GT(r->closest_m, -0.36);
  EXPECT_EQ(r->closest_to, "post");
  EXPECT_EQ(r->pose_source, "measured");
}

TEST(CourseMonitor, PassingBesideTheFinishLineOrCrossingItBackwardsIsNoFinish) {
  // A finish gate 1 m wide; the robot passes 1.5 m to its side.
  Fixture f(R"(leadtime-map 1
room hall -1 -3  11 -3  11 3  -1 3
course gate start 0 0 0 finish 8 -0.5 8 0.5
)");
  f.monitor.begin(at(0.0));
  EXPECT_FALSE(drive(f.monitor, 0.0, 10.0, 0.05, [](double t) { return std::pair{t, 1.5}; }).has_value());
  EXPECT_TRUE(f.monitor.running());

  // From beyond the line back through it: the wrong way.
  Fixture g(R"(leadtime-map 1
room hall -1 -3  11 -3  11 3  -1 3
course gate start 0 0 0 finish 8 -0.5 8 0.5
)");
  g.monitor.begin(at(0.0));
  EXPECT_FALSE(drive(g.monitor, 0.0, 4.0, 0.05, [](double t) { return std::pair{10.0 - t, 0.0}; }).has_value());
}

TEST(CourseMonitor, ARunPastItsTimeLimitEndsIncomplete) {
  Fixture f;
  f.monitor.begin(at(100.0));
  EXPECT_FALSE(f.monitor.check_time(at(100.0 + 180.0)).has_value());
  const auto r = f.monitor.check_time(at(100.0 + 180.001));
  ASSERT_TRUE(r.has_value());
  EXPECT_FALSE(r->completed);
  EXPECT_EQ(r->reason, "did not cross the finish line within 180 s");
  EXPECT_EQ(r->pose_source, "none");
  const auto j = nlohmann::json::parse(r->outcome_json());
  EXPECT_EQ(j["completed"], false);
  EXPECT_TRUE(j["course_time_s"].is_null());
  EXPECT_EQ(j["reason"], "did not cross the finish line within 180 s");
}

TEST(CourseMonitor, ALatePoseIsLeftOutOfThePath) {
  Fixture f;
  f.monitor.begin(at(0.0));
  EXPECT_FALSE(f.monitor.update(pose(1.0, 1.0, 0.0), at(1.0)).has_value());
  EXPECT_FALSE(f.monitor.update(pose(2.0, 2.0, 0.0), at(2.0)).has_value());
  EXPECT_FALSE(f.monitor.update(pose(1.5, 1.5, 1.9), at(2.1)).has_value());  // measured before the newest
  const auto r = f.monitor.update(pose(9.0, 9.0, 0.0), at(9.0));
  ASSERT_TRUE(r.has_value());
  EXPECT_NEAR(r->path_m, 8.0, 1e-9);
  EXPECT_NEAR(r->closest_m, 0.55, 1e-3);  // the late pose, 0.1 m from the wall, never counted
}

TEST(CourseMonitor, AtTheStartMeansNearItFacingItsWayAndStopped) {
  Fixture f;
  const auto p = [](double x, double y, double heading_deg, double speed) {
    return CoursePose{at(0.0), x, y, heading_deg * M_PI / 180.0, speed, true, 0};
  };
  EXPECT_TRUE(f.monitor.at_start(p(0.3, 0.3, 20.0, 0.0)));
  EXPECT_TRUE(f.monitor.at_start(p(0.0, 0.0, -29.0, 0.04)));
  EXPECT_TRUE(f.monitor.at_start(p(0.0, 0.0, 360.0, 0.0)));  // a full turn is the same heading
  EXPECT_FALSE(f.monitor.at_start(p(0.4, 0.35, 0.0, 0.0)));  // 0.53 m away
  EXPECT_FALSE(f.monitor.at_start(p(0.0, 0.0, 31.0, 0.0)));
  EXPECT_FALSE(f.monitor.at_start(p(0.0, 0.0, 0.0, 0.06)));
  EXPECT_FALSE(f.monitor.at_start(p(0.0, 0.0, 0.0, -0.06)));  // reversing is moving too
}

TEST(CourseMonitor, TheOutcomeCarriesEveryMeasureInItsUnits) {
  Fixture f;
  f.monitor.begin(at(0.0));
  const auto r = drive(f.monitor, 0.0, 20.0, 0.05, [](double t) { return std::pair{t, 0.0}; });
  ASSERT_TRUE(r.has_value());
  const auto j = nlohmann::json::parse(r->outcome_json());
  EXPECT_EQ(j["completed"], true);
  EXPECT_NEAR(j["course_time_s"].get<double>(), 7.98, 1e-4);
  EXPECT_EQ(j["collisions"], 0);
  EXPECT_NEAR(j["closest_m"].get<double>(), 0.55, 1e-4);
  EXPECT_EQ(j["closest_to"], "post");
  EXPECT_EQ(j["pose_source"], "ground_truth");
  EXPECT_TRUE(j.contains("path_m"));
  EXPECT_TRUE(j.contains("departure_s"));
  EXPECT_FALSE(j.contains("reason"));
}

}  // namespace
}  // namespace leadtime::server::experiments
