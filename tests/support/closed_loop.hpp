#pragma once

// A server session (its link core and its haptic loop) and a robot agent on
// one virtual clock, joined by two emulated links: the whole predictive loop,
// deterministic and many times faster than real time. Used by the closed-loop
// tests and bench_prediction.

#include <array>
#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "robot_agent/agent_core.hpp"
#include "robot_agent/sim_robot.hpp"
#include "server/haptics/haptic_loop.hpp"
#include "server/session/haptic_params.hpp"
#include "server/session/session_core.hpp"
#include "tests/support/link_ends.hpp"
#include "tests/support/test_key.hpp"
#include "shared/link/link_emulator.hpp"

namespace leadtime::testing {

class CountingSink final : public storage::RecordSink {
 public:
  bool record(storage::Record r) override {
    if (std::holds_alternative<storage::CommandRecord>(r)) ++commands;
    if (std::holds_alternative<storage::OdometryRecord>(r)) ++odometry;
    if (const auto* h = std::get_if<storage::HapticSampleRecord>(&r)) {
      ++haptic_samples;
      spin_samples += h->spin;
    }
    if (const auto* c = std::get_if<storage::CommandRecord>(&r)) spin_commands += c->spin;
    if (const auto* e = std::get_if<storage::EventRecord>(&r)) events.push_back(e->kind);
    return true;
  }
  int commands = 0;
  int odometry = 0;
  int haptic_samples = 0;
  int spin_samples = 0;
  int spin_commands = 0;
  std::vector<std::string> events;
};

struct ClosedLoop {
  using ns = std::chrono::nanoseconds;

  server::ServerConfig config = server::default_config();
  wire::LinkKey key = test_key();
  CountingSink records;
  ns offset{0};  // agent clock − server clock
  link::LinkProfile up_profile = link::LinkProfile::parse("delay=60ms");    // server → agent
  link::LinkProfile down_profile = link::LinkProfile::parse("delay=60ms");  // agent → server
  bool up_cut = false;
  std::vector<std::vector<std::byte>>* capture_up = nullptr;  // a copy of every datagram the session sends, when set
  agent::AgentCoreOptions agent_options;
  agent::SimRobotParams robot_params;
  std::unique_ptr<haptics::HapticChannels> channels;
  std::unique_ptr<server::SessionCore> session;
  std::unique_ptr<haptics::HapticLoop> haptics;
  const haptics::ObstacleField* obstacles = nullptr;
  std::unique_ptr<agent::SimRobot> robot;  // the agent's (simulated) robot
  std::unique_ptr<agent::AgentCore> agent;
  std::unique_ptr<link::LinkEmulator> up;
  std::unique_ptr<link::LinkEmulator> down;
  ns now = std::chrono::seconds(1000);
  std::int64_t input_sequence = 0;

  void start() {
    channels = std::make_unique<haptics::HapticChannels>();
    session = std::make_unique<server::SessionCore>(7, config, key, records, *channels, now);
    haptics = std::make_unique<haptics::HapticLoop>(server::haptic_loop_params(config), *channels, obstacles, now);
    robot = std::make_unique<agent::SimRobot>(robot_params);
    agent = std::make_unique<agent::AgentCore>(agent_options, *robot, key, now + offset);
    up = std::make_unique<link::LinkEmulator>(up_profile);
    down = std::make_unique<link::LinkEmulator>(down_profile);
  }

  void input(double speed, double curvature) {
    (void)session->on_input(now, server::OperatorInput{++input_sequence, 0.0, {speed, curvature}, "script"});
  }

  // Runs `duration` in 1 ms ticks; `each` is called at the start of every tick.
  void run(ns duration, const std::function<void()>& each = {}) {
    const ns end = now + duration;
    while (now < end) {
      now += std::chrono::milliseconds(1);
      if (each) each();
      // The haptic loop first, as if its thread had just run: it forces the
      // handle with the prediction of the tick before, and the session takes
      // the handle's command of this instant.
      haptics->step(now);
      session->advance(now);
      session->drain([&](std::span<const std::byte> b) {
        if (capture_up != nullptr) capture_up->emplace_back(b.begin(), b.end());
        if (!up_cut) up->submit(now, b);
      });
      up->deliver_due(now, [&](std::span<const std::byte> b) {
        (void)agent->on_datagram(now + offset, b, server_address());
        if (!agent->reply().empty()) down->submit(now, agent->reply());
      });
      agent->advance(now + offset);
      agent->drain([&](std::span<const std::byte> b) { down->submit(now, b); });
      down->deliver_due(now, [&](std::span<const std::byte> b) { session->on_datagram(now, b); });
    }
  }
};

}  // namespace leadtime::testing
