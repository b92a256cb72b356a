#include "shared/world/collision_world.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "shared/core/error.hpp"

namespace leadtime::world {
namespace {

// A 10 m x 8 m room with a round table, a desk and a marker that is no obstacle.
const char* const room_text =
    "leadtime-map 1\n"
    "room lab 0 0 10 0 10 8 0 8\n"
    "circle table 5 4 0.5\n"
    "rect desk 2 6 2 1 0\n"
    "object start model start pose 8 2 0 footprint none\n";

CollisionWorld lab(double radius_m) {
  return CollisionWorld(parse_world_map(room_text, "lab.map"), radius_m);
}

TEST(CollisionWorld, ACircleGrowsByTheRobotRadius) {
  const CollisionWorld w = lab(0.25);
  EXPECT_TRUE(disc_collides(w, 5.0 + 0.74, 4.0));
  EXPECT_FALSE(disc_collides(w, 5.0 + 0.76, 4.0));
  EXPECT_NEAR(clearance_m(w, 6.0, 4.0), 0.25, 1e-12);
  EXPECT_NEAR(clearance_m(w, 5.0, 4.0), -0.75, 1e-12);
  EXPECT_EQ(nearest_thing(w, 5.8, 4.0), "table");
}

TEST(CollisionWorld, ARectangleGrowsIntoACapsuleOutlineWithRoundCorners) {
  const CollisionWorld w = lab(0.25);  // desk: x 1..3, y 5.5..6.5
  EXPECT_TRUE(disc_collides(w, 3.24, 6.0));
  EXPECT_FALSE(disc_collides(w, 3.26, 6.0));
  EXPECT_TRUE(disc_collides(w, 2.0, 5.26));
  // Off the corner (3, 6.5) the grown shape is round, not square.
  EXPECT_TRUE(disc_collides(w, 3.17, 6.67));   // 0.240 m from the corner
  EXPECT_FALSE(disc_collides(w, 3.18, 6.68));  // 0.255 m
  EXPECT_NEAR(clearance_m(w, 3.3, 6.9), std::hypot(0.3, 0.4) - 0.25, 1e-12);
  // Deep inside: the interior is solid, not only the capsules around the edges.
  EXPECT_TRUE(disc_collides(w, 2.0, 6.0));
  EXPECT_NEAR(clearance_m(w, 2.0, 6.0), -0.75, 1e-12);
  EXPECT_EQ(nearest_thing(w, 2.0, 5.2), "desk");
}

TEST(CollisionWorld, WallsKeepTheRobotInsideTheRoom) {
  const CollisionWorld w = lab(0.25);
  EXPECT_TRUE(disc_collides(w, 0.24, 3.0));
  EXPECT_FALSE(disc_collides(w, 0.26, 3.0));
  EXPECT_TRUE(disc_collides(w, 9.9, 7.9));
  EXPECT_NEAR(clearance_m(w, 0.5, 3.0), 0.25, 1e-12);
  // Outside the room is solid however far from the walls.
  EXPECT_TRUE(disc_collides(w, -3.0, 3.0));
  EXPECT_NEAR(clearance_m(w, -1.0, 3.0), -1.25, 1e-12);
  EXPECT_EQ(nearest_thing(w, 0.1, 3.0), "lab");
  // The marker occupies nothing.
  EXPECT_FALSE(disc_collides(w, 8.0, 2.0));
  EXPECT_NEAR(clearance_m(w, 8.0, 2.0), 1.75, 1e-12);
}

TEST(CollisionWorld, TouchingIsNotColliding) {
  const CollisionWorld w = lab(0.25);
  EXPECT_FALSE(disc_collides(w, 5.75, 4.0));
  EXPECT_TRUE(disc_collides(w, 5.75 - 1e-6, 4.0));
}

TEST(CollisionWorld, ZeroRadiusIsThePointRobot) {
  const CollisionWorld w(parse_world_map("leadtime-map 1\nroom r 0 0 10 0 10 8 0 8\nrect wall 3 4 0.02 6 0\n", "t"),
                         0.0);
  EXPECT_TRUE(disc_collides(w, 3.0, 4.0));
  EXPECT_TRUE(disc_collides(w, 3.009, 1.01));
  EXPECT_FALSE(disc_collides(w, 3.011, 4.0));
  EXPECT_FALSE(disc_collides(w, 0.001, 4.0));
  EXPECT_NEAR(clearance_m(w, 2.5, 4.0), 0.49, 1e-12);
}

TEST(CollisionWorld, PiecesAreBuiltPerBody) {
  const CollisionWorld w = lab(0.25);
  // Four walls, the table and the desk; the marker makes none.
  EXPECT_EQ(w.bodies().size(), 6u);
  EXPECT_EQ(w.bands().size(), 4u + 4u);
  // A wall has both end caps; the desk a cap per corner; the table one disc.
  EXPECT_EQ(w.discs().size(), 4u * 2u + 1u + 4u);
  EXPECT_EQ(CollisionWorld(parse_world_map(room_text, "lab.map"), 0.0).discs().size(), 1u);
}

TEST(CollisionWorld, ARadiusMustBeFiniteAndNotNegative) {
  const WorldMap map = parse_world_map(room_text, "lab.map");
  EXPECT_THROW(CollisionWorld(map, -0.1), Error);
  EXPECT_THROW(CollisionWorld(map, std::nan("")), Error);
}

}  // namespace
}  // namespace leadtime::world
