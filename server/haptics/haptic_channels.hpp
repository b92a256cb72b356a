#pragma once

// What crosses between a session's haptics thread and its other threads
// (docs/architecture.md, "Threads"). Every channel has one writer thread and
// one reader thread, and neither ever waits:
//   link → haptics   prediction        the driving room's corrected prediction ycorr (newest wins)
//   haptics → link   command           the handle's command, when a device drives
//   bridge → haptics device            the newest device sample
//   haptics → bridge handle            the virtual handle, for the bridge's coupling
//   haptics → API    loop              the loop's period statistics
//   haptics → link   samples           every cycle with a device, for the recorder (a ring)
//   API → haptics    obstacle_forces   a driving study's block turns the obstacle force off (an atomic flag)

#include <atomic>
#include <chrono>
#include <cstdint>

#include "server/predict/smith_predictor.hpp"
#include "shared/concurrency/latest_value.hpp"
#include "shared/concurrency/spsc_ring.hpp"
#include "shared/models/diff_drive.hpp"
#include "shared/protocol/bridge_wire.hpp"

namespace leadtime::haptics {

// The newest device sample and when the server received it.
struct DeviceInput {
  bridge_wire::DeviceFrame frame;
  std::chrono::nanoseconds received_at{};
  bool connected = false;  // false: the bridge has gone
};

// The command the handle gives, once per haptic cycle.
struct HandleCommand {
  drive::Command command;
  std::chrono::nanoseconds time{};
  bool live = false;  // a device is connected and engaged
  bool rotate_mode = false;
  bool arm = false;   // a catching room: arm_target is the command, not `command`
  bridge_wire::Vec3 arm_target_m;  // the can's base, room frame, inside the virtual walls
};

// Period and duration of the loop, in microseconds: over all cycles so far
// (percentiles from a fixed histogram) and over the last second (rate).
struct LoopStatistics {
  std::uint64_t cycles = 0;
  double rate_hz = 0.0;  // cycles in the last whole second
  double period_p50_us = 0.0;
  double period_p99_us = 0.0;
  double period_max_us = 0.0;
  double duration_p50_us = 0.0;  // work per cycle
  double duration_p99_us = 0.0;
  double duration_max_us = 0.0;
  std::uint64_t overruns = 0;  // periods over twice the target
  bool realtime = false;       // SCHED_FIFO granted
  bool running = false;
};

// One haptic cycle while a device is connected, for the recorder.
struct HapticSample {
  std::chrono::nanoseconds time{};
  std::uint64_t device_sequence = 0;
  bridge_wire::Vec3 device_position_m;
  bridge_wire::Vec3 device_velocity_mps;
  std::uint32_t buttons = 0;
  bool engaged = false;
  bool rotate_mode = false;
  bridge_wire::Vec3 handle_position_m;
  bridge_wire::Vec3 environment_force_n;  // all force laws on the handle
  bridge_wire::Vec3 coupling_force_n;     // the coupling's pull on the handle
  double obstacle_fx_n = 0.0;
  double obstacle_fy_n = 0.0;
  std::uint32_t collision_points = 0;
  drive::Command command;
};

struct HapticChannels {
  concurrency::LatestValue<predict::Prediction> prediction;
  concurrency::LatestValue<HandleCommand> command;
  concurrency::LatestValue<DeviceInput> device;
  concurrency::LatestValue<bridge_wire::HandleFrame> handle;
  concurrency::LatestValue<LoopStatistics> loop;
  static constexpr std::size_t sample_queue_limit = 4096;  // 4 s of cycles
  concurrency::SpscRing<HapticSample, sample_queue_limit> samples;  // haptics → link, for the recorder
  std::atomic<std::uint64_t> samples_dropped{0};  // the link did not drain the samples in time
  // API → haptics: the obstacle force on (the default) or off, as a driving
  // study's block asks (its systems "forces" and "no_forces").
  std::atomic<bool> obstacle_forces{true};
};

}  // namespace leadtime::haptics
