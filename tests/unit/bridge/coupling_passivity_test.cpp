// The bridge core and the sim device against a stand-in server written here:
// a virtual handle of small mass held by the same spring-damper coupling,
// frames crossing a delayed link both ways, all on a virtual clock. The
// coupling two-port (thesis Fig. 2.15) must stay passive (eq. 2.1): over a
// minute of scripted operator motion it never puts out more energy than it
// took in.

#include "web/bridge/bridge_core.hpp"

#include <gtest/gtest.h>

#include <deque>
#include <vector>

#include "web/bridge/sim_device.hpp"
#include "shared/haptics/virtual_coupling.hpp"

namespace leadtime::bridge {
namespace {

using namespace std::chrono_literals;
using std::chrono::nanoseconds;

Eigen::Vector3d vec(const bridge_wire::Vec3& v) { return {v.x, v.y, v.z}; }
bridge_wire::Vec3 wire(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

struct InFlight {
  nanoseconds arrives{0};
  std::vector<std::byte> bytes;
};

// A one-way link of fixed delay that carries encoded frames.
class DelayLine {
 public:
  explicit DelayLine(nanoseconds delay) : delay_(delay) {}
  void send(nanoseconds now, const bridge_wire::Frame& f) {
    InFlight m{now + delay_, std::vector<std::byte>(bridge_wire::max_frame_size)};
    m.bytes.resize(bridge_wire::encode(f, m.bytes));
    queue_.push_back(std::move(m));
  }
  // The frames due by `now`, oldest first.
  template <typename F>
  void deliver(nanoseconds now, F&& on_frame) {
    while (!queue_.empty() && queue_.front().arrives <= now) {
      bridge_wire::Frame f;
      EXPECT_EQ(bridge_wire::decode(queue_.front().bytes, f), bridge_wire::DecodeError::ok);
      on_frame(f, queue_.front().arrives);
      queue_.pop_front();
    }
  }

 private:
  nanoseconds delay_;
  std::deque<InFlight> queue_;
};

// The server's end: a virtual handle (mass, a little damping to ground)
// coupled to the newest device sample it has, answering each device frame.
class StandInServer {
 public:
  explicit StandInServer(haptics::CouplingParams coupling) : coupling_(coupling) {}

  void receive(const bridge_wire::DeviceFrame& d) { device_ = d; }

  // Advances the handle over [now, now + dt] with the coupling force held;
  // returns the force the coupling put on the handle.
  Eigen::Vector3d step(double dt_s) {
    const Eigen::Vector3d on_device = haptics::coupling_force(coupling_, vec(device_.position_m),
                                                             vec(device_.velocity_mps), position_m, velocity_mps);
    const Eigen::Vector3d on_handle = -on_device - handle_damping_n_s_per_m * velocity_mps;
    velocity_mps += (dt_s / handle_mass_kg) * on_handle;
    position_m += dt_s * velocity_mps;
    return -on_device;
  }

  bridge_wire::HandleFrame answer(nanoseconds now) const {
    bridge_wire::HandleFrame h;
    h.device_sequence = device_.sequence;
    h.server_time = now;
    h.position_m = wire(position_m);
    h.velocity_mps = wire(velocity_mps);
    h.stiffness_n_per_m = coupling_.stiffness_n_per_m;
    h.damping_n_s_per_m = coupling_.damping_n_s_per_m;
    h.flags = bridge_wire::handle_active;
    return h;
  }

  static constexpr double handle_mass_kg = 0.05;
  static constexpr double handle_damping_n_s_per_m = 0.2;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_mps = Eigen::Vector3d::Zero();

 private:
  haptics::CouplingParams coupling_;
  bridge_wire::DeviceFrame device_;
};

struct Outcome {
  haptics::PassivityObserver observer;
  double device_work_j = 0.0;  // what the coupling's force did on the device, from its displacements
  SimEnergy sim_energy;
  double max_force_n = 0.0;
  double later_peak_j = -1e300;  // the largest energy out after the first round trip
  std::uint64_t rendering_cycles = 0;
  std::uint64_t cycles = 0;
};

// `seconds` of the loop at 1 kHz with `one_way` delay in each direction.
Outcome run_loop(const std::string& script, nanoseconds one_way, haptics::CouplingParams coupling, int seconds) {
  SimDevice sim(SimParams{}, HandScript::builtin(script));
  BridgeCore core(sim, {});
  StandInServer server(coupling);
  server.position_m = sim.position_m();  // the spring starts relaxed: E(0) = 0
  DelayLine to_server(one_way), to_bridge(one_way);
  ReceivedHandle newest;
  Outcome out;

  constexpr nanoseconds period = 1ms;
  const double dt_s = 1e-3;
  // The last period's forces, held over it, and where the two ends started it.
  Eigen::Vector3d device_force = Eigen::Vector3d::Zero(), handle_force = Eigen::Vector3d::Zero();
  Eigen::Vector3d device_from = sim.position_m(), handle_step = Eigen::Vector3d::Zero();
  const nanoseconds end = std::chrono::seconds(seconds);
  for (nanoseconds t = 0ns; t <= end; t += period) {
    to_bridge.deliver(t, [&](const bridge_wire::Frame& f, nanoseconds arrived) {
      newest.frame = std::get<bridge_wire::HandleFrame>(f);
      newest.received_at = arrived;
      ++newest.count;
    });
    const Cycle c = core.step(t, newest, true);
    if (t > 0ns) {
      // Eq. 2.1's ports take the force the neighbour applies to the coupling:
      // the reaction to the coupling's force on the device and on the handle.
      const Eigen::Vector3d device_step = c.device.position_m - device_from;
      out.observer.add(-device_force, device_step / dt_s, -handle_force, handle_step / dt_s, dt_s);
      out.device_work_j += device_force.dot(device_step);
      if (t > 2 * one_way + period) out.later_peak_j = std::max(out.later_peak_j, out.observer.energy_out_j());
    }
    device_force = c.force.force_n;
    device_from = c.device.position_m;
    out.max_force_n = std::max(out.max_force_n, c.force.force_n.norm());
    to_server.send(t, c.device_frame);

    to_server.deliver(t, [&](const bridge_wire::Frame& f, nanoseconds) {
      server.receive(std::get<bridge_wire::DeviceFrame>(f));
      to_bridge.send(t, server.answer(t));
    });
    const Eigen::Vector3d handle_from = server.position_m;
    handle_force = server.step(dt_s);
    handle_step = server.position_m - handle_from;
  }
  out.sim_energy = sim.energy();
  out.rendering_cycles = core.counters().cycles_by_state[static_cast<std::size_t>(ForceState::rendering)];
  out.cycles = core.counters().cycles;
  return out;
}

const haptics::CouplingParams coupling{400.0, 4.0};  // the server's defaults

// Not quite zero, and not rounding: until the first handle frame is back (one
// round trip) the bridge renders nothing, while the server's end already
// pulls its handle after the device, so that port puts out a little energy
// nobody put in at the other: ~1e-20 J for a hand starting to move at 2 ms
// each way. A loop made active by delay puts out joules.
constexpr double startup_allowance_j = 1e-12;

TEST(BridgePassivity, TheCouplingStaysPassiveForAMinuteOfReachingWithTwoMillisecondsEachWay) {
  const Outcome o = run_loop("catch-reach", 2ms, coupling, 60);
  EXPECT_LE(o.observer.peak_energy_out_j(), startup_allowance_j);
  EXPECT_LT(o.observer.energy_out_j(), -1.0) << "over the minute the coupling took in well over a joule";
  // It was a real test: the coupling carried force and energy the whole time.
  EXPECT_GE(o.rendering_cycles, o.cycles - 5) << "force rendered from the first round trip on";
  EXPECT_GT(o.max_force_n, 0.5);
  EXPECT_GT(o.observer.energy_absorbed_j(), 0.05);
  EXPECT_GT(o.sim_energy.hand_work_j, 0.05);
  // Port 1 as the device's own bookkeeping has it (mean sub-step velocities, not displacements).
  EXPECT_NEAR(o.device_work_j, o.sim_energy.device_work_j, 1e-3 * o.observer.energy_absorbed_j());
}

TEST(BridgePassivity, TheCouplingStaysPassiveForAMinuteOfDrivingWithTwoMillisecondsEachWay) {
  const Outcome o = run_loop("drive-square", 2ms, coupling, 60);
  EXPECT_LE(o.observer.peak_energy_out_j(), startup_allowance_j);
  EXPECT_GT(o.observer.peak_energy_out_j(), 0.0) << "the start-up output the allowance is for";
  EXPECT_LT(o.later_peak_j, o.observer.peak_energy_out_j()) << "nothing more is put out once both ends render";
  EXPECT_LT(o.observer.energy_out_j(), -0.01);
}

TEST(BridgePassivity, TheObserverCatchesACouplingThatDelayMakesActive) {
  // The same loop with 25 ms each way and a tenth of the damping: the
  // delayed spring pumps energy in faster than the damper takes it out.
  const Outcome o = run_loop("catch-reach", 25ms, {400.0, 0.4}, 60);
  EXPECT_FALSE(o.observer.passive());
  EXPECT_GT(o.observer.peak_energy_out_j(), 1.0);
  EXPECT_NEAR(o.max_force_n, 8.0, 1e-9) << "it ends up banging against the force limit";
}

}  // namespace
}  // namespace leadtime::bridge
