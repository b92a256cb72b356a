#include "web/bridge/bridge_core.hpp"

#include <gtest/gtest.h>

#include "shared/core/error.hpp"

namespace leadtime::bridge {
namespace {

using namespace std::chrono_literals;
using std::chrono::nanoseconds;

// A device that reports what the test says and remembers what it was told.
class FakeDevice final : public HapticDevice {
 public:
  FakeDevice() {
    info_.backend = "fake";
    info_.model = "test double";
    info_.force_limit_n = 8.0;
    info_.renders_force = true;
    state.engaged = true;
  }
  const DeviceInfo& info() const noexcept override { return info_; }
  DeviceState read(nanoseconds now) noexcept override {
    last_read = now;
    ++reads;
    return state;
  }
  void apply_force(const Eigen::Vector3d& force_n) noexcept override {
    applied = force_n;
    ++applies;
  }

  DeviceInfo info_;
  DeviceState state;
  Eigen::Vector3d applied = Eigen::Vector3d::Constant(99.0);
  nanoseconds last_read{-1};
  int reads = 0;
  int applies = 0;
};

ReceivedHandle handle_at(const Eigen::Vector3d& position_m, nanoseconds received_at, std::uint64_t count,
                         std::uint64_t answers = 0) {
  ReceivedHandle h;
  h.frame.device_sequence = answers;
  h.frame.position_m = {position_m.x(), position_m.y(), position_m.z()};
  h.frame.stiffness_n_per_m = 400.0;
  h.frame.damping_n_s_per_m = 4.0;
  h.frame.flags = bridge_wire::handle_active;
  h.received_at = received_at;
  h.count = count;
  return h;
}

TEST(BridgeCore, CouplingForcePullsTheDeviceTowardTheHandle) {
  FakeDevice device;
  BridgeCore core(device, {});
  const auto h = handle_at({0.01, 0.0, -0.005}, 100ms, 1);
  const Cycle c = core.step(100ms, h, true);
  EXPECT_EQ(c.force.state, ForceState::rendering);
  // k·Δx = 400 N/m × (1 cm, 0, −0.5 cm)
  EXPECT_NEAR(c.force.force_n.x(), 4.0, 1e-12);
  EXPECT_NEAR(c.force.force_n.y(), 0.0, 1e-12);
  EXPECT_NEAR(c.force.force_n.z(), -2.0, 1e-12);
  EXPECT_EQ(device.applied, c.force.force_n) << "what was decided is what the device got";
}

TEST(BridgeCore, DampingActsOnRelativeVelocityAndTheHandleIsExtrapolatedByItsAge) {
  FakeDevice device;
  device.state.velocity_mps = {0.05, 0.0, 0.0};
  BridgeCore core(device, {});
  auto h = handle_at({0.0, 0.0, 0.0}, 100ms, 1);
  h.frame.velocity_mps = {0.0, 0.1, 0.0};
  const Cycle c = core.step(102ms, h, true);  // the frame is 2 ms old
  ASSERT_EQ(c.force.state, ForceState::rendering);
  EXPECT_EQ(c.force.handle_age, 2ms);
  // x: damping only, 4 × (0 − 0.05); y: spring to 0.1 m/s × 2 ms = 0.2 mm ahead, plus damping 4 × 0.1
  EXPECT_NEAR(c.force.force_n.x(), -0.2, 1e-12);
  EXPECT_NEAR(c.force.force_n.y(), 400.0 * 0.0002 + 0.4, 1e-12);
  EXPECT_NEAR(c.force.force_n.z(), 0.0, 1e-12);
}

TEST(BridgeCore, ForceIsLimitedToTheDeviceLimitInTheSameDirection) {
  FakeDevice device;
  BridgeCore core(device, {});
  const auto h = handle_at({0.03, 0.04, 0.0}, 0ms, 1);  // 5 cm away: 20 N unlimited
  const Cycle c = core.step(0ms, h, true);
  EXPECT_NEAR(c.force.force_n.norm(), 8.0, 1e-12);
  EXPECT_NEAR(c.force.force_n.x(), 8.0 * 0.6, 1e-12);
  EXPECT_NEAR(c.force.force_n.y(), 8.0 * 0.8, 1e-12);

  CoreConfig lower;
  lower.force_limit_n = 2.5;
  BridgeCore gentle(device, lower);
  EXPECT_EQ(gentle.force_limit_n(), 2.5);
  EXPECT_NEAR(gentle.step(0ms, h, true).force.force_n.norm(), 2.5, 1e-12);
}

TEST(BridgeCore, ForceIsExactlyZeroWithinTenMillisecondsOfTheLastFrame) {
  // 1 kHz cycles; the last handle frame arrives 0.3 ms after a cycle, then nothing.
  FakeDevice device;
  BridgeCore core(device, {});
  const nanoseconds last_frame = 100ms + 300us;
  const auto h = handle_at({0.01, 0.0, 0.0}, last_frame, 7);
  nanoseconds first_zero{-1};
  for (nanoseconds t = 101ms; t <= 130ms; t += 1ms) {
    const Cycle c = core.step(t, h, true);
    if (t - last_frame <= 5ms) {
      EXPECT_EQ(c.force.state, ForceState::rendering) << "at " << (t - last_frame).count() << " ns";
      EXPECT_GT(c.force.force_n.norm(), 3.9);
    } else {
      EXPECT_EQ(c.force.state, ForceState::stale);
      EXPECT_EQ(c.force.force_n, Eigen::Vector3d::Zero());
      EXPECT_EQ(device.applied, Eigen::Vector3d::Zero()) << "exactly zero, not small";
      if (first_zero < 0ns) first_zero = t;
    }
  }
  EXPECT_EQ(first_zero - last_frame, 5700us);
  EXPECT_LE(first_zero - last_frame, 10ms);
  EXPECT_EQ(core.counters().stale_events, 1u);
  EXPECT_EQ(core.counters().cycles_by_state[static_cast<std::size_t>(ForceState::stale)], 25u);
}

TEST(BridgeCore, AShorterStaleTimeoutZeroesSooner) {
  FakeDevice device;
  CoreConfig config;
  config.stale_timeout = 2ms;
  BridgeCore core(device, config);
  const auto h = handle_at({0.01, 0.0, 0.0}, 0ms, 1);
  EXPECT_EQ(core.step(2ms, h, true).force.state, ForceState::rendering);
  EXPECT_EQ(core.step(2ms + 1ns, h, true).force.state, ForceState::stale);
}

TEST(BridgeCore, ANewFrameRestoresTheForce) {
  FakeDevice device;
  BridgeCore core(device, {});
  EXPECT_EQ(core.step(20ms, handle_at({0.01, 0, 0}, 0ms, 1), true).force.state, ForceState::stale);
  const Cycle c = core.step(21ms, handle_at({0.01, 0, 0}, 20500us, 2), true);
  EXPECT_EQ(c.force.state, ForceState::rendering);
  EXPECT_NEAR(c.force.force_n.x(), 4.0, 1e-12);
}

TEST(BridgeCore, NoForceWhenDisengagedDisconnectedInactiveOrBeforeAnyFrame) {
  FakeDevice device;
  BridgeCore core(device, {});
  const auto h = handle_at({0.01, 0.0, 0.0}, 10ms, 1);

  EXPECT_EQ(core.step(10ms, ReceivedHandle{}, true).force.state, ForceState::no_handle);
  EXPECT_EQ(device.applied, Eigen::Vector3d::Zero());

  EXPECT_EQ(core.step(10ms, h, false).force.state, ForceState::disconnected);
  EXPECT_EQ(device.applied, Eigen::Vector3d::Zero());

  auto inactive = h;
  inactive.frame.flags = 0;
  EXPECT_EQ(core.step(10ms, inactive, true).force.state, ForceState::inactive);
  EXPECT_EQ(device.applied, Eigen::Vector3d::Zero());

  device.state.engaged = false;
  const Cycle released = core.step(10ms, h, true);
  EXPECT_EQ(released.force.state, ForceState::disengaged);
  EXPECT_EQ(device.applied, Eigen::Vector3d::Zero());
  EXPECT_EQ(released.device_frame.flags & bridge_wire::device_engaged, 0u);

  device.state.engaged = true;
  const Cycle held = core.step(10ms, h, true);
  EXPECT_EQ(held.force.state, ForceState::rendering);
  EXPECT_NE(held.device_frame.flags & bridge_wire::device_engaged, 0u);
  EXPECT_NEAR(device.applied.x(), 4.0, 1e-12);
}

TEST(BridgeCore, DeviceFramesCarryTheFreshStateInSequence) {
  FakeDevice device;
  device.info_.simulated = true;
  device.state.position_m = {0.01, 0.02, 0.03};
  device.state.velocity_mps = {-0.1, 0.2, -0.3};
  device.state.buttons = 0b110;
  BridgeCore core(device, {});
  const Cycle a = core.step(5ms, ReceivedHandle{}, false);
  const Cycle b = core.step(6ms, ReceivedHandle{}, false);
  EXPECT_EQ(device.last_read, 6ms);
  EXPECT_EQ(device.reads, 2);
  EXPECT_EQ(device.applies, 2) << "a force, zero or not, every cycle";
  EXPECT_EQ(a.device_frame.sequence, 1u);
  EXPECT_EQ(b.device_frame.sequence, 2u);
  EXPECT_EQ(b.device_frame.device_time, 6ms);
  EXPECT_EQ(b.device_frame.position_m.y, 0.02);
  EXPECT_EQ(b.device_frame.velocity_mps.z, -0.3);
  EXPECT_EQ(b.device_frame.buttons, 0b110u);
  EXPECT_EQ(b.device_frame.flags, bridge_wire::device_engaged | bridge_wire::device_simulated);
}

TEST(BridgeCore, RoundTripIsArrivalMinusTheAnsweredFramesTime) {
  FakeDevice device;
  BridgeCore core(device, {});
  ReceivedHandle none;
  for (int i = 0; i < 5; ++i) (void)core.step(std::chrono::milliseconds(i), none, true);  // frames 1..5 at 0..4 ms
  const Cycle c = core.step(5ms, handle_at({0, 0, 0}, 4700us, 1, 3), true);  // answers frame 3, made at 2 ms
  ASSERT_TRUE(c.round_trip.has_value());
  EXPECT_EQ(*c.round_trip, 2700us);
  const Cycle again = core.step(6ms, handle_at({0, 0, 0}, 4700us, 1, 3), true);
  EXPECT_FALSE(again.round_trip.has_value()) << "the same frame counts once";
  const Cycle unknown = core.step(7ms, handle_at({0, 0, 0}, 6900us, 2, 9999), true);
  EXPECT_FALSE(unknown.round_trip.has_value()) << "answers a frame never sent";
  EXPECT_EQ(core.counters().handles_seen, 2u);
  EXPECT_EQ(core.counters().unmatched_handles, 1u);
}

TEST(BridgeCore, RefusesUnsafeSettings) {
  FakeDevice device;
  CoreConfig config;
  config.stale_timeout = 10ms;
  EXPECT_THROW(BridgeCore(device, config), Error) << "10 ms is already too late";
  config.stale_timeout = 0ms;
  EXPECT_THROW(BridgeCore(device, config), Error);
  config.stale_timeout = 9ms;
  EXPECT_NO_THROW(BridgeCore(device, config));
  config.force_limit_n = 8.5;
  try {
    BridgeCore core(device, config);
    ADD_FAILURE() << "a limit above the device's own was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("8 N"), std::string::npos) << e.what();
  }
  config.force_limit_n = -1.0;
  EXPECT_THROW(BridgeCore(device, config), Error);
  // A device that does not render force may have its nominal limit raised (it only scales a cue).
  device.info_.renders_force = false;
  config.force_limit_n = 20.0;
  EXPECT_EQ(BridgeCore(device, config).force_limit_n(), 20.0);
}

TEST(BridgeCore, ReleaseRendersZero) {
  FakeDevice device;
  BridgeCore core(device, {});
  (void)core.step(0ms, handle_at({0.01, 0, 0}, 0ms, 1), true);
  ASSERT_GT(device.applied.norm(), 1.0);
  core.release();
  EXPECT_EQ(device.applied, Eigen::Vector3d::Zero());
}

}  // namespace
}  // namespace leadtime::bridge
