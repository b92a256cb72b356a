#include "shared/world/arc_contact.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <string>

#include "shared/models/diff_drive.hpp"
#include "tests/support/random_world.hpp"

namespace leadtime::world {
namespace {

constexpr double pi = std::numbers::pi;

CollisionWorld world_of(const std::string& things, double radius_m) {
  return CollisionWorld(parse_world_map("leadtime-map 1\nroom r 0 0 10 0 10 8 0 8\n" + things, "t.map"), radius_m);
}

Point2 along(const Pose2& start, double curvature, double direction, double s) {
  return testing::point_along(start, curvature, direction, s);
}

TEST(ArcContact, StraightIntoTheWallsAheadAndBehind) {
  const CollisionWorld w = world_of("", 0.25);
  const Pose2 p{5.0, 4.0, 0.0};
  EXPECT_NEAR(first_contact_distance(w, p, 0.0, +1.0, 10.0), 4.75, 1e-12);
  EXPECT_NEAR(first_contact_distance(w, p, 0.0, -1.0, 10.0), 4.75, 1e-12);
  EXPECT_EQ(first_contact_distance(w, p, 0.0, +1.0, 3.0), 3.0);  // free: the whole length
  EXPECT_NEAR(first_contact_distance(w, {5.0, 4.0, pi / 2}, 0.0, +1.0, 10.0), 3.75, 1e-12);
  // 30° off the wall's normal: the path to the wall is longer by 1/cos 30°.
  EXPECT_NEAR(first_contact_distance(w, {5.0, 4.0, pi / 6}, 0.0, +1.0, 10.0), 4.75 / std::cos(pi / 6), 1e-12);
}

TEST(ArcContact, StraightAtACircleHeadOnAndOffCentre) {
  const CollisionWorld w = world_of("circle c 5 4 0.5\n", 0.25);
  EXPECT_NEAR(first_contact_distance(w, {1.0, 4.0, 0.0}, 0.0, 1.0, 9.0), 3.25, 1e-12);
  EXPECT_NEAR(first_contact_distance(w, {1.0, 4.5, 0.0}, 0.0, 1.0, 9.0), 4.0 - std::sqrt(0.75 * 0.75 - 0.25), 1e-12);
  // Passing 0.76 m from the centre: clear of the table, on to the wall.
  EXPECT_NEAR(first_contact_distance(w, {1.0, 4.76, 0.0}, 0.0, 1.0, 9.0), 8.75, 1e-12);
}

TEST(ArcContact, ACurvedPathMeetsACircleWhereTheTwoCirclesCross) {
  const CollisionWorld w = world_of("circle c 6.5 5 0.5\n", 0.25);
  // κ = 1: the path circles (5, 5) at radius 1, starting at its bottom (angle −π/2) anticlockwise.
  // It meets the grown circle (6.5, 5; 0.75) at angle −β, cos β = (1 + 1.5² − 0.75²) / (2 · 1.5).
  const double beta = std::acos((1.0 + 2.25 - 0.5625) / 3.0);
  EXPECT_NEAR(first_contact_distance(w, {5.0, 4.0, 0.0}, 1.0, 1.0, 6.0), pi / 2 - beta, 1e-12);
  // Turning right instead it circles (5, 3) and never comes near; after one full turn it is back at the start.
  EXPECT_EQ(first_contact_distance(w, {5.0, 4.0, 0.0}, -1.0, 1.0, 20.0), 20.0);
  // Backwards with κ = 1 the robot also circles (5, 5), clockwise from the bottom: 3π/2 − β round to the table.
  EXPECT_NEAR(first_contact_distance(w, {5.0, 4.0, 0.0}, 1.0, -1.0, 6.0), 3 * pi / 2 - beta, 1e-12);
}

TEST(ArcContact, ContactLateInTheSecondHalfOfATurn) {
  // Radius 0.5 around (5, 4.5); a post at its leftmost point, 3/4 of a turn from the start.
  const CollisionWorld w = world_of("circle post 4.5 4.5 0.01\n", 0.05);
  const double short_of_it = 2.0 * std::asin(0.06 / (2.0 * 0.5));  // the turn that 6 cm of chord takes
  const double expected = 0.5 * (1.5 * pi - short_of_it);
  EXPECT_NEAR(first_contact_distance(w, {5.0, 4.0, 0.0}, 2.0, 1.0, 10.0), expected, 1e-12);
  EXPECT_EQ(first_contact_distance(w, {5.0, 4.0, 0.0}, 2.0, 1.0, expected - 1e-3), expected - 1e-3);
}

TEST(ArcContact, NearlyStraightArcsAgreeWithTheStraightLine) {
  const CollisionWorld w = world_of("circle c 5 4.3 0.5\n", 0.25);
  const Pose2 p{1.0, 4.0, 0.0};
  const double straight = first_contact_distance(w, p, 0.0, 1.0, 9.0);
  EXPECT_NEAR(straight, 4.0 - std::sqrt(0.75 * 0.75 - 0.09), 1e-12);
  EXPECT_EQ(first_contact_distance(w, p, 1e-13, 1.0, 9.0), straight);
  // Bending the path by κ moves it sideways by about κs²/2 near the contact.
  for (const double kappa : {1e-9, 1e-7, 1e-5}) {
    const double d = first_contact_distance(w, p, kappa, 1.0, 9.0);
    EXPECT_NEAR(d, straight, 2.0 * kappa * straight * straight) << "kappa " << kappa;
    EXPECT_NE(d, 9.0);
  }
}

// Issue 4: a wall thinner than a braking step. Sampling the stop point only
// (thesis Fig. 3.8) finds nothing; the swept arc does.
TEST(ArcContact, AThinWallIsNeverJumpedOver) {
  for (const double radius : {0.0, 0.05}) {
    const CollisionWorld w = world_of("rect thin 3 4 0.02 6 0\n", radius);  // x 2.99..3.01
    const Pose2 start{1.0, 4.0, 0.0};
    // Braking from 2.45 m/s at 1 m/s² stops 3 m on, past the wall: the stop point is free.
    const double brake_length = 2.45 * 2.45 / 2.0;
    const Point2 stop = along(start, 0.0, 1.0, brake_length);
    EXPECT_FALSE(disc_collides(w, stop.x_m, stop.y_m)) << "R " << radius;
    EXPECT_NEAR(first_contact_distance(w, start, 0.0, 1.0, brake_length), 1.99 - radius, 1e-12) << "R " << radius;
    // The same on a curved arc: it crosses the wall around y = 4.2 and ends beyond it.
    const double kappa = 0.1;
    const Point2 curved_stop = along(start, kappa, 1.0, brake_length);
    EXPECT_GT(curved_stop.x_m, 3.01 + radius);
    EXPECT_FALSE(disc_collides(w, curved_stop.x_m, curved_stop.y_m));
    const double d = first_contact_distance(w, start, kappa, 1.0, brake_length);
    EXPECT_LT(d, 2.1);
    const Point2 at = along(start, kappa, 1.0, d);
    EXPECT_NEAR(at.x_m, 2.99 - radius, 1e-12) << "R " << radius;
  }
}

TEST(ArcContact, AStartInContactGoesNowhereButATouchingStartMayLeave) {
  const CollisionWorld w = world_of("circle c 5 4 0.5\n", 0.25);
  EXPECT_EQ(first_contact_distance(w, {5.5, 4.0, 0.0}, 0.0, 1.0, 2.0), 0.0);  // overlapping
  EXPECT_EQ(first_contact_distance(w, {0.1, 4.0, 0.0}, 0.0, 1.0, 2.0), 0.0);  // in the wall
  // Exactly touching the table: driving into it goes nowhere, away from it (or past it) is free.
  const Pose2 touching{5.75, 4.0, pi};
  EXPECT_LT(first_contact_distance(w, touching, 0.0, 1.0, 1.0), 1e-12);
  EXPECT_EQ(first_contact_distance(w, touching, 0.0, -1.0, 1.0), 1.0);
  EXPECT_EQ(first_contact_distance(w, {5.75, 4.0, pi / 2}, 0.0, 1.0, 1.0), 1.0);   // tangent
  EXPECT_EQ(first_contact_distance(w, {5.75, 4.0, pi / 2}, -2.0, 1.0, 1.0), 1.0);  // curving away
  EXPECT_LT(first_contact_distance(w, {5.75, 4.0, pi / 2}, 2.0, 1.0, 1.0), 1e-6);  // curving in
  EXPECT_EQ(first_contact_distance(w, {5.0, 2.0, 0.0}, 0.0, 1.0, 0.0), 0.0);
}

TEST(ArcContact, TheFanCullsBodiesOutOfReach) {
  const CollisionWorld w = world_of("circle a 2 2 0.2\ncircle b 8 6 0.2\n", 0.25);
  const ArcFan near_a(w, {2.0, 3.0, 0.0}, 1.0);
  // Within 1 m (plus bounding radii) of (2, 3): circle a and the walls x = 0 (mid (0, 4), bound 4.25)
  // and y = 0 (mid (5, 0), bound 5.25) and y = 8; not b, nor the wall x = 10.
  EXPECT_EQ(near_a.bodies_in_reach(), 4u);
  EXPECT_EQ(near_a.first_contact_distance(0.0, 1.0, 1.0), 1.0);
  EXPECT_EQ(near_a.first_contact_distance(0.0, 1.0, 0.5), 0.5);
  EXPECT_NEAR(ArcFan(w, {2.0, 3.0, -pi / 2}, 1.0).first_contact_distance(0.0, 1.0, 1.0), 1.0 - 0.45, 1e-12);
}

TEST(ArcContact, MoreBodiesInReachThanTheFanHoldsAreAllTried) {
  // 400 posts 0.1 m apart around the start: past the fan's limit of nearby bodies.
  WorldMap map = parse_world_map("leadtime-map 1\nroom r -5 -5 5 -5 5 5 -5 5\n", "posts.map");
  for (int i = 0; i < 20; ++i) {
    for (int j = 0; j < 20; ++j) {
      Entity e;
      e.name = "post-" + std::to_string(i) + "-" + std::to_string(j);
      e.footprint.kind = Footprint::Kind::circle;
      e.footprint.centre = {-0.95 + 0.1 * i, -0.95 + 0.1 * j};
      e.footprint.radius_m = 0.005;
      map.entities.push_back(e);
    }
  }
  const CollisionWorld w(map, 0.02);
  ASSERT_GT(w.bodies().size(), ArcFan::body_limit);
  const ArcFan fan(w, {0.0, 0.0, 0.3}, 1.0);
  EXPECT_EQ(fan.bodies_in_reach(), w.bodies().size());  // every body, the walls too
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int contacts = 0;
  for (int k = 0; k < 200; ++k) {
    const double kappa = 5.0 * u(rng), dir = u(rng) < 0 ? -1.0 : 1.0;
    const double fast = fan.first_contact_distance(kappa, dir, 1.0);
    const double slow = testing::marched_contact(w, {0.0, 0.0, 0.3}, kappa, dir, 1.0);
    contacts += fast < 1.0;
    EXPECT_NEAR(fast, std::min(slow, 1.0), 1e-3) << "kappa " << kappa << " dir " << dir;
  }
  EXPECT_GT(contacts, 150);  // most arcs meet a post
}

// ---- Cross-check against a slow reference over seeded random worlds ----

TEST(ArcContact, AgreesWithAMarchedReferenceOnSeededRandomWorlds) {
  std::mt19937_64 rng(20260404);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int cases = 0, in_contact = 0, contacts = 0, grazes = 0, worst_case = -1;
  double worst = 0.0;
  for (int world_index = 0; world_index < 200; ++world_index) {
    const WorldMap map = testing::random_world_map(rng);
    const double radii[] = {0.0, 0.05, 0.25};
    const CollisionWorld w(map, radii[rng() % 3]);
    for (int k = 0; k < 100; ++k, ++cases) {
      const Pose2 p{-3.0 + 6.0 * u(rng), -3.0 + 6.0 * u(rng), pi * (2.0 * u(rng) - 1.0)};
      double kappa = 0.0;
      switch (rng() % 4) {
        case 0:
          kappa = (rng() % 2 ? 1e-12 : 0.0);
          break;
        case 1:
          kappa = 0.2 * (2.0 * u(rng) - 1.0);
          break;
        case 2:
          kappa = 5.0 * (2.0 * u(rng) - 1.0);
          break;
        default:
          kappa = 20.0 * (2.0 * u(rng) - 1.0);
          break;  // several turns within the length
      }
      const double dir = rng() % 2 ? 1.0 : -1.0;
      const double length = rng() % 4 == 0 ? 8.0 * u(rng) : 1.5 * u(rng);
      const double fast = first_contact_distance(w, p, kappa, dir, length);
      if (disc_collides(w, p.x_m, p.y_m)) {
        ++in_contact;
        EXPECT_EQ(fast, 0.0) << "case " << cases;
        continue;
      }
      const double slow = testing::marched_contact(w, p, kappa, dir, length);
      ASSERT_GE(fast, 0.0);
      ASSERT_LE(fast, length);
      // Never later than the reference: the analytic answer must not miss a contact.
      ASSERT_LE(fast, std::min(slow, length) + 1e-3) << "case " << cases << " kappa " << kappa << " dir " << dir;
      if (fast < length) {
        ++contacts;
        // The contact point lies on a grown surface.
        const Point2 q = along(p, kappa, dir, fast);
        EXPECT_NEAR(clearance_m(w, q.x_m, q.y_m), 0.0, 1e-6) << "case " << cases;
      }
      const double gap = std::min(slow, length) - fast;
      if (gap > 1e-3) {
        ++grazes;  // the march stepped over a chord under 0.1 mm long
      } else if (std::abs(gap) > worst) {
        worst = std::abs(gap);
        worst_case = cases;
      }
    }
  }
  EXPECT_EQ(cases, 20000);
  EXPECT_LE(worst, 1e-3) << "case " << worst_case;         // the requirement
  EXPECT_LE(worst, 1e-4 + 1e-9) << "case " << worst_case;  // in fact: within one step of the march
  EXPECT_GT(contacts, 3000);                               // many random arcs hit something
  EXPECT_GT(in_contact, 3000);                             // and some start in contact
  EXPECT_LE(grazes, cases / 200);                          // a graze the march misses is rare
  RecordProperty("contacts", contacts);
  RecordProperty("grazes", grazes);
  std::printf("[ info ] %d arcs: %d contacts, %d starts in contact, %d grazes, worst gap %.2e m\n", cases, contacts,
              in_contact, grazes, worst);
}

}  // namespace
}  // namespace leadtime::world
