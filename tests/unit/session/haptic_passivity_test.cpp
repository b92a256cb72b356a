// The whole haptic path on a virtual clock: the bridge's sim device (a handle
// of mass held by a passive spring-damper hand following a script) and bridge
// core, 1 ms of transport each way to the server, the session's haptic loop
// (predictor, force laws, obstacle force in the office map, virtual handle and
// coupling), the link core and the agent over 60 ms each way, the simulated
// robot in the same map. The coupling two-port (thesis Fig. 2.15) is watched
// with the passivity observer of §2.3.2 (eq. 2.1) over 60 s: the energy it
// puts out must never exceed what went in, and no oscillation may grow.

#include "tests/support/closed_loop.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <deque>

#include "web/bridge/bridge_core.hpp"
#include "web/bridge/sim_device.hpp"
#include "server/world/site_world.hpp"
#include "shared/haptics/virtual_coupling.hpp"
#include "shared/world/collision_world.hpp"

namespace leadtime::testing {
namespace {

using namespace std::chrono_literals;
using std::chrono::nanoseconds;


template <typename T>
struct Delayed {
  nanoseconds due{0};
  T value;
};

struct Window {
  double sum_sq = 0.0;
  int n = 0;
  void add(double x) {
    sum_sq += x * x;
    ++n;
  }
  [[nodiscard]] double rms() const { return n > 0 ? std::sqrt(sum_sq / n) : 0.0; }
};

TEST(HapticPassivity, SixtySecondsOfDrivingAmongObstaclesWithLinkDelayPutOutNoEnergy) {
  ClosedLoop loop;  // 60 ms each way between server and agent
  const world::WorldMap map = world::load_world_map(std::string(LEADTIME_MAPS_DIR) + "/office.map");
  const server::SiteWorld site(map, loop.config);
  loop.obstacles = &site.obstacles();
  loop.robot_params.world = std::make_shared<const world::CollisionWorld>(map, loop.config.robot.radius_m);
  loop.agent_options.log_collisions = false;
  loop.start();
  loop.run(2s);  // clock sync before anyone drives

  bridge::SimDevice device(bridge::SimParams{}, bridge::HandScript::builtin("drive-square"));
  bridge::BridgeCore core(device, bridge::CoreConfig{});
  constexpr nanoseconds transport = 1ms;  // bridge ↔ server, each way
  std::deque<Delayed<bridge_wire::DeviceFrame>> to_server;
  std::deque<Delayed<bridge_wire::HandleFrame>> to_bridge;
  bridge::ReceivedHandle newest;

  haptics::PassivityObserver observer;  // E(0) = 0: the coupling starts relaxed
  Eigen::Vector3d device_force = Eigen::Vector3d::Zero();  // rendered since the last cycle
  Eigen::Vector3d device_position = device.position_m();
  Eigen::Vector3d handle_position = loop.haptics->last().handle_position_m;
  int obstacle_cycles = 0;
  int rendering_cycles = 0;
  double peak_force_n = 0.0;
  double peak_stretch_m = 0.0;
  Window early, late;  // how far apart the coupling's two ends are
  const nanoseconds start = loop.now;
  constexpr double dt_s = 0.001;

  loop.run(60s, [&] {
    const nanoseconds now = loop.now;
    // The server's last cycle: the coupling's force on the handle and how far the handle moved under it.
    const auto& cycle = loop.haptics->last();
    const Eigen::Vector3d handle_step = cycle.handle_position_m - handle_position;
    handle_position = cycle.handle_position_m;
    if (cycle.collision_points > 0 && cycle.obstacle_n.norm() > 0.05) ++obstacle_cycles;
    bridge_wire::HandleFrame h;
    if (loop.channels->handle.take(h)) to_bridge.push_back({now + transport, h});

    // The bridge: the newest handle frame in, one device cycle, its device frame out.
    while (!to_bridge.empty() && to_bridge.front().due <= now) {
      newest.frame = to_bridge.front().value;
      newest.received_at = now;
      ++newest.count;
      to_bridge.pop_front();
    }
    const bridge::Cycle c = core.step(now, newest, true);
    // Over the interval that just ended the device felt the force rendered at its start.
    const Eigen::Vector3d device_step = c.device.position_m - device_position;
    device_position = c.device.position_m;

    // Eq. 2.1: at each port the force its neighbour applies to the coupling
    // (the reaction to the coupling's force on it) and the port's mean
    // velocity over the interval, so power · dt is exactly the work done there.
    observer.add(-device_force, device_step / dt_s, -cycle.coupling_on_handle_n, handle_step / dt_s, dt_s);

    device_force = c.force.force_n;
    peak_force_n = std::max(peak_force_n, device_force.norm());
    rendering_cycles += c.force.state == bridge::ForceState::rendering;
    to_server.push_back({now + transport, c.device_frame});
    while (!to_server.empty() && to_server.front().due <= now) {
      loop.channels->device.publish(haptics::DeviceInput{to_server.front().value, now, true});
      to_server.pop_front();
    }

    const double t = std::chrono::duration<double>(now - start).count();
    const double stretch = (cycle.handle_position_m - c.device.position_m).norm();
    peak_stretch_m = std::max(peak_stretch_m, stretch);
    if (t > 5.0 && t <= 25.0) early.add(stretch);
    if (t > 40.0) late.add(stretch);
  });

  const auto s = loop.session->snapshot(loop.now);
  std::printf(
      "[ figures  ] 60 s: coupling energy out peak %.3g J (absorbed %.3f J); obstacle force on %d of 60000 cycles; "
      "force rendered on %d; peak %.2f N; stretch rms %.2f mm (5-25 s) vs %.2f mm (40-60 s), peak %.1f mm; "
      "robot collisions %u\n",
      observer.peak_energy_out_j(), observer.energy_absorbed_j(), obstacle_cycles, rendering_cycles, peak_force_n,
      1e3 * early.rms(), 1e3 * late.rms(), 1e3 * peak_stretch_m, loop.robot->collisions());
  // The operator really drove, among obstacles, through the coupling.
  EXPECT_EQ(s.input_source, "haptic");
  EXPECT_GT(rendering_cycles, 59000);
  EXPECT_GT(obstacle_cycles, 1000);
  EXPECT_GT(observer.energy_absorbed_j(), 1e-3);
  // Passive: what it has put out never exceeds what went in (E(0) = 0).
  EXPECT_LE(observer.peak_energy_out_j(), 1e-9);
  EXPECT_TRUE(observer.energy_out_j() <= 0.0);
  // No growing oscillation: the ends are no further apart late than early on.
  EXPECT_LT(late.rms(), 1.5 * early.rms() + 1e-4);
  EXPECT_LT(peak_stretch_m, 0.05);
}

}  // namespace
}  // namespace leadtime::testing
