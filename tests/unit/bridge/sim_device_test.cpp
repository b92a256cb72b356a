#include "web/bridge/sim_device.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include "shared/core/error.hpp"

namespace leadtime::bridge {
namespace {

using namespace std::chrono_literals;
using std::chrono::nanoseconds;

SimParams free_handle() {
  SimParams p;
  p.hand_stiffness_n_per_m = 0.0;
  p.hand_damping_n_s_per_m = 0.0;
  p.friction_n_s_per_m = 0.0;
  return p;
}

// Reads every `step` from `from` to `end` (and at `end`) with a constant force.
DeviceState run(SimDevice& sim, nanoseconds end, nanoseconds step, const Eigen::Vector3d& force_n,
                nanoseconds from = 0ns) {
  DeviceState s = sim.read(from);
  sim.apply_force(force_n);
  nanoseconds t = from;
  while (t < end) {
    t = std::min(end, t + step);
    s = sim.read(t);
    sim.apply_force(force_n);
  }
  return s;
}

TEST(SimDevice, DescribesItselfAsASimulatedForceDevice) {
  SimDevice sim(SimParams{}, HandScript::builtin("idle"));
  EXPECT_EQ(sim.info().backend, "sim");
  EXPECT_TRUE(sim.info().renders_force);
  EXPECT_TRUE(sim.info().simulated);
  EXPECT_EQ(sim.info().force_limit_n, 8.0);
  EXPECT_NE(sim.info().model.find("idle"), std::string::npos);
}

TEST(SimDevice, HeldStillByAnIdleHandItStaysAtTheCentre) {
  SimDevice sim(SimParams{}, HandScript::builtin("idle"));
  const DeviceState s = run(sim, 2s, 1ms, Eigen::Vector3d::Zero());
  EXPECT_EQ(s.position_m, Eigen::Vector3d::Zero());
  EXPECT_EQ(s.velocity_mps, Eigen::Vector3d::Zero());
  EXPECT_TRUE(s.engaged);
}

TEST(SimDevice, AFreeHandleAcceleratesAsFOverM) {
  SimDevice sim(free_handle(), HandScript::builtin("idle"));
  // 0.15 N on 0.15 kg: 1 m/s² for 0.1 s.
  const DeviceState s = run(sim, 100ms, 1ms, Eigen::Vector3d(0.15, 0.0, 0.0));
  EXPECT_NEAR(s.velocity_mps.x(), 0.1, 1e-12);
  // ½at² = 5 mm, plus the semi-implicit Euler's a·t·h/2 = 5 µm with 0.1 ms sub-steps.
  EXPECT_NEAR(s.position_m.x(), 0.005 + 0.000005, 1e-9);
  EXPECT_EQ(s.position_m.y(), 0.0);
}

TEST(SimDevice, AConstantForceStretchesTheHandByFOverK) {
  SimDevice sim(SimParams{}, HandScript::builtin("idle"));
  const DeviceState s = run(sim, 3s, 1ms, Eigen::Vector3d(0.0, 1.5, 0.0));
  EXPECT_NEAR(s.position_m.y(), 1.5 / 300.0, 1e-6);
  EXPECT_NEAR(sim.hand_force_n().y(), -1.5, 1e-3) << "the hand holds against the force";
}

TEST(SimDevice, TheHandFollowsItsScript) {
  SimDevice sim(SimParams{}, HandScript::builtin("push-forward"));
  DeviceState s = run(sim, 500ms, 1ms, Eigen::Vector3d::Zero());
  EXPECT_GT(s.velocity_mps.y(), 0.05) << "half way through the 1 s push";
  EXPECT_NEAR(sim.anchor().position_m.y(), 0.02, 1e-9) << "minimum jerk: half the distance at half the time";
  s = run(sim, 3s, 1ms, Eigen::Vector3d::Zero(), 500ms);
  EXPECT_NEAR(s.position_m.y(), 0.04, 1e-6);
  EXPECT_NEAR(s.velocity_mps.norm(), 0.0, 1e-6);
}

TEST(SimDevice, SoftEndStopsHoldItJustOutsideTheWorkspace) {
  SimParams p = free_handle();
  p.friction_n_s_per_m = 2.0;  // settle sooner
  SimDevice sim(p, HandScript::builtin("idle"));
  const DeviceState s = run(sim, 3s, 1ms, Eigen::Vector3d(6.0, 0.0, -3.0));
  EXPECT_NEAR(s.position_m.x(), 0.08 + 6.0 / 3000.0, 1e-6);
  EXPECT_NEAR(s.position_m.z(), -0.06 - 3.0 / 3000.0, 1e-6);
}

TEST(SimDevice, TheIntegrationDoesNotDependOnHowOftenItIsRead) {
  SimDevice every_ms(SimParams{}, HandScript::builtin("drive-square"));
  SimDevice once(SimParams{}, HandScript::builtin("drive-square"));
  SimDevice odd(SimParams{}, HandScript::builtin("drive-square"));
  const Eigen::Vector3d f(0.3, -0.2, 0.1);
  const DeviceState a = run(every_ms, 1500ms, 1ms, f);
  (void)once.read(0ns);
  once.apply_force(f);
  const DeviceState b = once.read(1500ms);
  EXPECT_EQ(a.position_m, b.position_m) << "the same 0.1 ms sub-steps either way";
  EXPECT_EQ(a.velocity_mps, b.velocity_mps);
  const DeviceState c = run(odd, 1500ms, 1500us / 7, f);  // sub-steps no longer line up
  EXPECT_NEAR((c.position_m - a.position_m).norm(), 0.0, 1e-6);
}

TEST(SimDevice, WorksAddUpToTheKineticEnergy) {
  SimDevice sim(SimParams{}, HandScript::builtin("catch-reach"));
  Eigen::Vector3d f = Eigen::Vector3d::Zero();
  (void)sim.read(0ns);
  for (nanoseconds t = 1ms; t <= 4s; t += 1ms) {
    const DeviceState s = sim.read(t);
    f = -2.0 * s.velocity_mps + Eigen::Vector3d(0.0, 0.0, 0.5);  // some force that does work both ways
    sim.apply_force(f);
  }
  const SimEnergy& e = sim.energy();
  EXPECT_GT(e.hand_work_j, 1e-4) << "the script moved the handle";
  EXPECT_LT(e.friction_work_j, 0.0);
  EXPECT_NEAR(e.device_work_j + e.hand_work_j + e.friction_work_j + e.stop_work_j, e.kinetic_j, 1e-12);
  EXPECT_NEAR(e.kinetic_j, 0.5 * 0.15 * sim.velocity_mps().squaredNorm(), 1e-15);
}

TEST(SimDevice, ExposesTheHandForceOnTheHandle) {
  SimDevice sim(SimParams{}, HandScript::builtin("push-forward"));
  (void)run(sim, 300ms, 1ms, Eigen::Vector3d::Zero());
  const Eigen::Vector3d expected = 300.0 * (sim.anchor().position_m - sim.position_m()) +
                                   5.0 * (sim.anchor().velocity_mps - sim.velocity_mps());
  EXPECT_NEAR((sim.hand_force_n() - expected).norm(), 0.0, 1e-12);
  EXPECT_GT(sim.hand_force_n().y(), 0.0) << "pulling forward";
}

TEST(SimDevice, RefusesImpossibleParameters) {
  SimParams p;
  p.mass_kg = 0.0;
  EXPECT_THROW(SimDevice(p, HandScript::builtin("idle")), Error);
  p = SimParams{};
  p.friction_n_s_per_m = -1.0;
  EXPECT_THROW(SimDevice(p, HandScript::builtin("idle")), Error);
  p = SimParams{};
  p.workspace.max_m.x() = p.workspace.min_m.x();
  EXPECT_THROW(SimDevice(p, HandScript::builtin("idle")), Error);
}

}  // namespace
}  // namespace leadtime::bridge
