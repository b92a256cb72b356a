#include "web/bridge/device_loop.hpp"

#include <gtest/gtest.h>

#include "web/bridge/sim_device.hpp"
#include "shared/core/error.hpp"

namespace leadtime::bridge {
namespace {

using namespace std::chrono_literals;
using std::chrono::nanoseconds;

struct Rig {
  SimDevice sim{SimParams{}, HandScript::builtin("idle")};
  BridgeCore core{sim, {}};
  DeviceFrameRing ring;
  HandleMailbox mailbox;
  std::atomic<bool> connected{true};
};

LoopConfig one_second_windows() {
  LoopConfig c;
  c.realtime_priority = 0;
  c.status_interval = 1s;
  return c;
}

TEST(BridgeDeviceLoop, EachCycleQueuesOneDeviceFrame) {
  Rig rig;
  DeviceLoop loop(rig.core, one_second_windows(), rig.ring, rig.mailbox, rig.connected);
  EXPECT_EQ(loop.period(), 1ms);
  for (int i = 0; i < 3; ++i) loop.cycle(std::chrono::milliseconds(i));
  bridge_wire::DeviceFrame f;
  for (std::uint64_t seq = 1; seq <= 3; ++seq) {
    ASSERT_TRUE(rig.ring.try_pop(f));
    EXPECT_EQ(f.sequence, seq);
    EXPECT_EQ(f.device_time, std::chrono::milliseconds(seq - 1));
  }
  EXPECT_FALSE(rig.ring.try_pop(f));
}

TEST(BridgeDeviceLoop, RendersTheNewestHandleFromTheMailbox) {
  Rig rig;
  DeviceLoop loop(rig.core, one_second_windows(), rig.ring, rig.mailbox, rig.connected);
  ReceivedHandle h;
  h.frame.position_m = {0.0, 0.005, 0.0};
  h.frame.stiffness_n_per_m = 400.0;
  h.frame.flags = bridge_wire::handle_active;
  h.received_at = 0ms;
  h.count = 1;
  rig.mailbox.publish(h);
  loop.cycle(0ms);
  EXPECT_NEAR(rig.sim.applied_force_n().y(), 2.0, 1e-12);
  rig.connected = false;
  loop.cycle(1ms);
  EXPECT_EQ(rig.sim.applied_force_n(), Eigen::Vector3d::Zero());
}

TEST(BridgeDeviceLoop, PublishesItsTimingOncePerWindow) {
  Rig rig;
  DeviceLoop loop(rig.core, one_second_windows(), rig.ring, rig.mailbox, rig.connected);
  LoopSummary s;
  bridge_wire::DeviceFrame f;
  // 1 kHz with one late cycle (3 ms) in the first second.
  nanoseconds t = 0ms;
  for (int i = 0; i <= 1000; ++i) {
    loop.cycle(t);
    while (rig.ring.try_pop(f)) {
    }
    t += (i == 500) ? 3ms : 1ms;
  }
  ASSERT_TRUE(loop.summaries().take(s));
  EXPECT_EQ(s.window, 1u);
  EXPECT_EQ(s.window_length, 1000ms);
  EXPECT_EQ(s.period.p50, 1ms);
  EXPECT_EQ(s.period.max, 3ms);
  EXPECT_NEAR(s.rate_hz, 998.0, 1e-9) << "999 cycles in 1 s after the first";
  EXPECT_EQ(s.counters.cycles, s.window_cycles);
  EXPECT_EQ(s.state, ForceState::no_handle);
  EXPECT_FALSE(loop.summaries().take(s)) << "one summary per window";
}

TEST(BridgeDeviceLoop, CountsFramesTheRingHadNoRoomFor) {
  Rig rig;
  LoopConfig c = one_second_windows();
  c.status_interval = 100ms;
  DeviceLoop loop(rig.core, c, rig.ring, rig.mailbox, rig.connected);
  for (int i = 0; i <= 100; ++i) loop.cycle(std::chrono::milliseconds(i));  // nobody drains the ring
  LoopSummary s;
  ASSERT_TRUE(loop.summaries().take(s));
  EXPECT_EQ(s.queue_full, 101u - device_queue_limit);
}

TEST(BridgeDeviceLoop, RefusesRatesAndTimeoutsThatBreakTheTenMillisecondRule) {
  Rig rig;
  LoopConfig c = one_second_windows();
  c.rate_hz = 20.0;
  EXPECT_THROW(DeviceLoop(rig.core, c, rig.ring, rig.mailbox, rig.connected), Error);
  c.rate_hz = 1000.0;
  c.realtime_priority = 100;
  EXPECT_THROW(DeviceLoop(rig.core, c, rig.ring, rig.mailbox, rig.connected), Error);
  c.realtime_priority = 0;
  CoreConfig slow;
  slow.stale_timeout = 9500us;  // + 1 ms period = 10.5 ms
  BridgeCore core(rig.sim, slow);
  try {
    DeviceLoop loop(core, c, rig.ring, rig.mailbox, rig.connected);
    ADD_FAILURE() << "accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("--stale-timeout-ms 9.5 ms"), std::string::npos) << e.what();
  }
  c.rate_hz = 2000.0;  // + 0.5 ms = 10 ms: just within
  EXPECT_NO_THROW(DeviceLoop(core, c, rig.ring, rig.mailbox, rig.connected));
}

}  // namespace
}  // namespace leadtime::bridge
