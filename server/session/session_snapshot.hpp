#pragma once

// A session's state at one instant, as the API and the state stream show it
// (server/session/snapshot_json.cpp): the link's part (server/session/agent_link.hpp)
// and the room's (driving_room.hpp or catching_room.hpp).

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>

#include "server/predict/smith_predictor.hpp"
#include "server/session/catching_snapshot.hpp"
#include "shared/link/clock_sync.hpp"
#include "shared/models/diff_drive.hpp"
#include "shared/protocol/wire.hpp"

namespace leadtime::server {

struct LinkStats {
  // The link's own.
  std::uint64_t time_requests_sent = 0;
  std::uint64_t datagrams_received = 0;  // authentic ones
  std::uint64_t out_of_order = 0;        // arrived after a newer one
  std::uint64_t agent_restarts = 0;      // handshakes with a new run of the agent
  std::uint64_t handshakes = 0;          // made, the first one included
  std::uint64_t hellos_sent = 0;
  std::uint64_t lost_estimate = 0;  // sequence numbers never seen
  double loss_rate = 0.0;
  double reorder_rate = 0.0;
  link::RoundTripStats round_trip;
  bool clock_synced = false;
  std::chrono::nanoseconds clock_offset{0};
  // The driving room's.
  std::uint64_t commands_sent = 0;
  std::uint64_t odometry_received = 0;
  std::uint64_t localizations_received = 0;
  double late_command_rate = 0.0;  // as the agent counts them
  bool watchdog_stop = false;      // the agent says it is braking for want of commands
};

struct SessionSnapshot {
  std::chrono::nanoseconds now{0};
  bool link_up = false;
  std::string link_down_reason;
  std::chrono::nanoseconds last_datagram_at{0};
  predict::Prediction prediction;  // robot τv ahead
  wire::Odometry measured;         // newest odometry as received (delayed)
  bool has_ground_truth = false;
  wire::GroundTruth ground_truth;       // SIMULATION ONLY
  double prediction_rms_error_m = 0.0;  // predicted vs true pose, when truth is known
  std::uint64_t prediction_error_samples = 0;
  drive::Command command;  // last sent
  bool input_live = false;
  std::chrono::nanoseconds last_input_at{0};
  std::string input_source;
  std::chrono::nanoseconds virtual_delay{0};
  bool adaptive_virtual_delay = false;
  std::chrono::nanoseconds virtual_delay_target{0};  // what adaptive τv is moving toward
  std::chrono::nanoseconds one_way_p99{0};           // server → agent, from clock sync
  LinkStats link;
  std::optional<CatchingSnapshot> catching;  // a catching room's session only
};

}  // namespace leadtime::server
