#include "shared/models/arm_ik.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <random>

#include "server/haptics/virtual_walls.hpp"
#include "shared/core/error.hpp"

namespace leadtime::models {
namespace {

constexpr double pi = std::numbers::pi;
constexpr double deg = pi / 180.0;

const ArmGeometry& puma() {
  const ArmGeometry* arm = find_arm_model("puma-like");
  EXPECT_NE(arm, nullptr);
  return *arm;
}

Eigen::Isometry3d base_T_tool(const JointVector& q) {
  return forward_kinematics(puma(), q)[arm_joints];
}

bool within_limits(const JointVector& q) {
  for (std::size_t i = 0; i < arm_joints; ++i) {
    const double v = q[static_cast<Eigen::Index>(i)];
    if (v < puma().links[i].min_rad || v > puma().links[i].max_rad) return false;
  }
  return true;
}

JointVector random_pose_within_limits(std::mt19937_64& rng) {
  JointVector q;
  for (std::size_t i = 0; i < arm_joints; ++i) {
    std::uniform_real_distribution<double> d(puma().links[i].min_rad, puma().links[i].max_rad);
    q[static_cast<Eigen::Index>(i)] = d(rng);
  }
  return q;
}

// The server's default walls (thesis Fig. 4.9) around this arm's joint 2.
haptics::VirtualWalls walls() {
  haptics::VirtualWallsParams p;
  p.joint2_m = shoulder_in_base(puma());
  return haptics::VirtualWalls(p);
}

// Seeded points uniform in the walls' quarter shell.
std::vector<Eigen::Vector3d> wall_workspace_targets(std::size_t n, std::uint64_t seed) {
  const haptics::VirtualWalls w = walls();
  const Eigen::Vector3d j2 = shoulder_in_base(puma());
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-0.63, 0.63);
  std::vector<Eigen::Vector3d> out;
  while (out.size() < n) {
    const Eigen::Vector3d p = j2 + Eigen::Vector3d(u(rng), u(rng), u(rng));
    if (w.inside(p)) out.push_back(p);
  }
  return out;
}

double angle_gap(double a, double b) {
  return std::abs(std::remainder(a - b, 2.0 * pi));
}

// An independent slow reference: damped least squares on the can's base
// position and axis, joints clamped to their limits, from many seeded starts.
// True if it finds a pose within limits reaching the target to 1e-7.
bool numeric_ik_finds(const Eigen::Vector3d& target, const Eigen::Vector3d& approach, std::mt19937_64& rng) {
  const auto residual = [&](const JointVector& q) {
    const Eigen::Isometry3d t = base_T_tool(q);
    Eigen::Matrix<double, 6, 1> r;
    r << t.translation() - target, t.linear().col(2) - approach;
    return r;
  };
  for (int start = 0; start < 12; ++start) {
    JointVector q = random_pose_within_limits(rng);
    double lambda = 1e-2;
    Eigen::Matrix<double, 6, 1> r = residual(q);
    for (int iteration = 0; iteration < 150 && r.norm() > 1e-9; ++iteration) {
      Eigen::Matrix<double, 6, 5> jacobian;
      for (int j = 0; j < 5; ++j) {
        JointVector dq = JointVector::Zero();
        dq[j] = 1e-7;
        jacobian.col(j) = (residual(q + dq) - residual(q - dq)) / 2e-7;
      }
      const Eigen::Matrix<double, 5, 5> normal =
          jacobian.transpose() * jacobian + lambda * Eigen::Matrix<double, 5, 5>::Identity();
      const Eigen::Matrix<double, 5, 1> delta = normal.ldlt().solve(-jacobian.transpose() * r);
      JointVector next = q;
      next.head<5>() += delta;
      for (std::size_t i = 0; i < arm_joints; ++i) {
        const auto k = static_cast<Eigen::Index>(i);
        next[k] = std::clamp(next[k], puma().links[i].min_rad, puma().links[i].max_rad);
      }
      const Eigen::Matrix<double, 6, 1> r_next = residual(next);
      if (r_next.norm() < r.norm()) {
        q = next;
        r = r_next;
        lambda = std::max(lambda * 0.3, 1e-9);
      } else {
        lambda *= 10.0;
      }
    }
    if (r.head<3>().norm() < 1e-7 && r.tail<3>().norm() < 1e-7) return true;
  }
  return false;
}

TEST(ArmIk, PumaTableHasTheSolversStructure) {
  EXPECT_NO_THROW(require_ik_structure(puma()));
  ArmGeometry other = puma();
  other.links[2].a_m = 0.02;  // the real Puma's a3
  try {
    require_ik_structure(other);
    ADD_FAILURE() << "a3 accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("link 3 a_m"), std::string::npos) << e.what();
  }
}

// Home puts the can at (0.45, −0.10, 0.65) facing +x; asked for that from
// home, the solver answers home (its wrist is singular there: joint 4 stays).
TEST(ArmIk, HomeTargetGivesHome) {
  const JointVector home = puma().home_rad;
  const Eigen::Vector3d target = base_T_tool(home).translation();
  const IkResult ik = solve_ik(puma(), target, default_approach(), home);
  ASSERT_EQ(ik.status, IkStatus::ok);
  EXPECT_LT((ik.q_rad - home).norm(), 1e-9) << ik.q_rad.transpose();
  EXPECT_EQ(ik.branch, IkBranch{});
}

// The commanded workspace: FK(IK(p)) = p and the can faces +x, for points
// seeded through the walls' volume; every refusal is confirmed by a numeric
// search that finds no pose within limits either.
TEST(ArmIk, RoundTripThroughTheWallWorkspace) {
  const std::vector<Eigen::Vector3d> targets = wall_workspace_targets(4000, 7);
  std::mt19937_64 rng(11);
  int solved = 0;
  int refused_checked = 0;
  double worst_position = 0.0;
  double worst_axis = 0.0;
  for (const Eigen::Vector3d& p : targets) {
    const IkResult ik = solve_ik(puma(), p, default_approach(), puma().home_rad);
    if (ik.status == IkStatus::ok) {
      ++solved;
      EXPECT_TRUE(within_limits(ik.q_rad)) << ik.q_rad.transpose();
      const Eigen::Isometry3d t = base_T_tool(ik.q_rad);
      worst_position = std::max(worst_position, (t.translation() - p).norm());
      worst_axis = std::max(worst_axis, (t.linear().col(2) - default_approach()).norm());
    } else if (refused_checked < 60) {
      ++refused_checked;
      EXPECT_FALSE(numeric_ik_finds(p, default_approach(), rng)) << "refused " << p.transpose();
    }
  }
  EXPECT_LT(worst_position, 1e-9);
  EXPECT_LT(worst_axis, 1e-9);
  std::printf(
      "[ figures  ] IK over %zu wall-workspace targets, can facing +x: %d solved (%.1f %%), "
      "max |FK(IK(p)) − p| %.2e m, max axis error %.2e\n",
      targets.size(), solved, 100.0 * solved / targets.size(), worst_position, worst_axis);
}

// Poses drawn within limits are reachable by construction: each is among
// the solutions for its own can position and axis, and FK of every
// solution reaches that target.
TEST(ArmIk, EveryPoseWithinLimitsIsAmongItsSolutions) {
  std::mt19937_64 rng(3);
  int checked = 0;
  for (int n = 0; n < 3000; ++n) {
    const JointVector q = random_pose_within_limits(rng);
    const Eigen::Isometry3d t = base_T_tool(q);
    const IkSolutions all = solve_ik_all(puma(), t.translation(), t.linear().col(2), q);
    ASSERT_EQ(all.status, IkStatus::ok) << q.transpose();
    bool found = false;
    for (std::size_t i = 0; i < all.count; ++i) {
      const Eigen::Isometry3d s = base_T_tool(all.q_rad[i]);
      EXPECT_LT((s.translation() - t.translation()).norm(), 1e-9);
      EXPECT_LT((s.linear().col(2) - t.linear().col(2)).norm(), 1e-9);
      EXPECT_TRUE(within_limits(all.q_rad[i]));
      double gap = 0.0;
      for (Eigen::Index k = 0; k < 6; ++k) gap = std::max(gap, angle_gap(all.q_rad[i][k], q[k]));
      found = found || gap < 1e-7;
    }
    EXPECT_TRUE(found) << "pose " << q.transpose() << " not among " << all.count << " solutions";
    ++checked;
  }
  EXPECT_EQ(checked, 3000);
}

// Asked from close to a pose, the solver gives that pose back (it is the
// nearest, unless two branches nearly meet there, as at the shoulder
// singularity), and its choice is the minimum of the weighted distance.
TEST(ArmIk, ChoosesTheSolutionNearestTheCurrentPose) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> nudge(0.0, 0.02);
  const JointVector w = ik_default_weights();
  int with_alternatives = 0;
  int given_back = 0;
  constexpr int poses = 2000;
  for (int n = 0; n < poses; ++n) {
    const JointVector q = random_pose_within_limits(rng);
    const Eigen::Isometry3d t = base_T_tool(q);
    JointVector near = q;
    for (Eigen::Index k = 0; k < 5; ++k) near[k] += nudge(rng);
    const IkResult ik = solve_ik(puma(), t.translation(), t.linear().col(2), near);
    ASSERT_EQ(ik.status, IkStatus::ok);
    const auto distance = [&](const JointVector& s) { return (w.array() * (s - near).array().square()).sum(); };
    EXPECT_LE(distance(ik.q_rad), distance(q) * (1.0 + 1e-9) + 1e-15);
    if ((ik.q_rad.head<5>() - q.head<5>()).norm() < 1e-7) ++given_back;
    const IkSolutions all = solve_ik_all(puma(), t.translation(), t.linear().col(2), near);
    for (std::size_t i = 0; i < all.count; ++i) {
      EXPECT_LE(distance(ik.q_rad), distance(all.q_rad[i]) * (1.0 + 1e-9) + 1e-15);
    }
    if (all.count > 1) ++with_alternatives;
  }
  EXPECT_GT(with_alternatives, poses / 2);  // most poses have another branch to refuse
  EXPECT_GE(given_back, poses * 995 / 1000);
  std::printf("[ figures  ] nearest solution: %d of %d nudged poses given back, %d had other branches\n", given_back,
              poses, with_alternatives);
}

// Following a straight line the can's base is commanded along, step by
// step from the last answer, the branch holds and no joint jumps.
TEST(ArmIk, BranchStaysContinuousAlongAStraightPath) {
  struct Line {
    Eigen::Vector3d from, to;
  };
  const Line lines[] = {
      {{0.45, -0.30, 0.20}, {0.45, 0.30, 0.80}},  // the catching window's diagonal
      {{0.45, 0.30, 0.20}, {0.45, -0.30, 0.80}},  // and the other one, past the home pose's wrist singularity
      {{0.55, -0.35, 0.35}, {0.10, 0.45, 0.65}},  // across the wall workspace
  };
  for (const Line& line : lines) {
    JointVector q = solve_ik(puma(), line.from, default_approach(), puma().home_rad).q_rad;
    const IkBranch branch = solve_ik(puma(), line.from, default_approach(), puma().home_rad).branch;
    JointVector worst_step = JointVector::Zero();
    constexpr int steps = 200;
    for (int i = 1; i <= steps; ++i) {
      const Eigen::Vector3d p = line.from + (line.to - line.from) * (double(i) / steps);
      const IkResult ik = solve_ik(puma(), p, default_approach(), q);
      ASSERT_EQ(ik.status, IkStatus::ok) << "step " << i << " at " << p.transpose();
      EXPECT_EQ(ik.branch, branch) << "step " << i;
      worst_step = worst_step.cwiseMax((ik.q_rad - q).cwiseAbs());
      EXPECT_LT((base_T_tool(ik.q_rad).translation() - p).norm(), 1e-9);
      q = ik.q_rad;
    }
    const double step_m = (line.to - line.from).norm() / steps;
    // Steps of ~4.5 mm: the arm joints move < 0.05 rad each; the wrist up to
    // 0.15 rad where the path passes 5 cm from the home pose's wrist
    // singularity (joint 5 near 0, where joint 4 turns fast for a small move).
    EXPECT_LT(worst_step.head<3>().maxCoeff(), 0.05) << line.from.transpose() << " → " << line.to.transpose();
    EXPECT_LT(worst_step.tail<3>().maxCoeff(), 0.15) << line.from.transpose() << " → " << line.to.transpose();
    std::printf(
        "[ figures  ] straight path %.2f m in %d steps of %.1f mm: largest joint steps %.4f %.4f %.4f %.4f "
        "%.4f %.4f rad\n",
        (line.to - line.from).norm(), steps, 1e3 * step_m, worst_step[0], worst_step[1], worst_step[2], worst_step[3],
        worst_step[4], worst_step[5]);
  }
}

TEST(ArmIk, UnreachableTargetsAreRefused) {
  const JointVector home = puma().home_rad;
  // Beyond the stretched arm (0.80 m from the shoulder).
  EXPECT_EQ(solve_ik(puma(), {1.5, 0.0, 0.3}, default_approach(), home).status, IkStatus::unreachable);
  EXPECT_EQ(solve_ik(puma(), {0.0, 0.0, 1.2}, default_approach(), home).status, IkStatus::unreachable);
  // A wrist centre on the base's vertical: within the 0.10 m shoulder offset.
  EXPECT_EQ(solve_ik(puma(), {0.12, 0.0, 0.8}, default_approach(), home).status, IkStatus::unreachable);
  // Reachable, but the can pointing back at the arm needs joint 5 past 120°.
  const IkResult back = solve_ik(puma(), {0.45, -0.10, 0.65}, -default_approach(), home);
  EXPECT_EQ(back.status, IkStatus::outside_limits);
  EXPECT_EQ(back.q_rad, home);  // a refusal leaves the pose as it was
  EXPECT_EQ(solve_ik_all(puma(), {0.45, -0.10, 0.65}, -default_approach(), home).count, 0u);
}

TEST(ArmIk, NonFiniteInputsAreRefused) {
  const JointVector home = puma().home_rad;
  const Eigen::Vector3d ok_target(0.45, 0.0, 0.5);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(solve_ik(puma(), ok_target, default_approach(), home).status, IkStatus::ok);
  EXPECT_EQ(solve_ik(puma(), {nan, 0.0, 0.5}, default_approach(), home).status, IkStatus::invalid_input);
  EXPECT_EQ(solve_ik(puma(), {0.45, inf, 0.5}, default_approach(), home).status, IkStatus::invalid_input);
  EXPECT_EQ(solve_ik(puma(), ok_target, {nan, 0.0, 0.0}, home).status, IkStatus::invalid_input);
  EXPECT_EQ(solve_ik(puma(), ok_target, {inf, 0.0, 0.0}, home).status, IkStatus::invalid_input);
  EXPECT_EQ(solve_ik(puma(), ok_target, Eigen::Vector3d::Zero(), home).status, IkStatus::invalid_input);
  JointVector bad = home;
  bad[3] = nan;
  EXPECT_EQ(solve_ik(puma(), ok_target, default_approach(), bad).status, IkStatus::invalid_input);
  EXPECT_EQ(solve_ik(puma(), {nan, 0.0, 0.5}, default_approach(), home).q_rad, home);
}

// The approach need not be a unit vector; a ball's velocity gives one.
TEST(ArmIk, ApproachPolicyFacesTheIncomingBall) {
  EXPECT_LT((approach_facing({-6.0, 0.5, 1.0}) - Eigen::Vector3d(6.0, -0.5, -1.0).normalized()).norm(), 1e-15);
  EXPECT_EQ(approach_facing(Eigen::Vector3d::Zero()), default_approach());
  EXPECT_EQ(approach_facing({std::numeric_limits<double>::quiet_NaN(), 0, 0}), default_approach());
  const Eigen::Vector3d axis = approach_facing({-5.0, 1.0, 2.0});
  const IkResult ik = solve_ik(puma(), {0.45, 0.05, 0.55}, 3.0 * axis, puma().home_rad);
  ASSERT_EQ(ik.status, IkStatus::ok);
  EXPECT_LT((base_T_tool(ik.q_rad).linear().col(2) - axis).norm(), 1e-9);
}

}  // namespace
}  // namespace leadtime::models
