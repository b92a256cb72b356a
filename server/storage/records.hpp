#pragma once

// What a session hands the recorder: one struct per kind of sample, each
// written as one row of its table (stream_catalog_tables.hpp pairs every
// column with the member it is written from).

#include <array>
#include <chrono>
#include <cstdint>
#include <string>
#include <string_view>
#include <variant>

namespace leadtime::storage {

struct CommandRecord {
  std::int64_t session_id = 0;
  std::uint64_t sequence = 0;
  std::chrono::nanoseconds issued_at{0};
  std::chrono::nanoseconds exec_at{0};
  double speed_mps = 0.0;
  double curvature_per_m = 0.0;
  bool spin = false;  // a turn on the spot at turn_rate_radps
  double turn_rate_radps = 0.0;
};

struct OdometryRecord {
  std::int64_t session_id = 0;
  std::uint64_t sequence = 0;
  std::chrono::nanoseconds measured_at{0};
  std::chrono::nanoseconds received_at{0};
  double x_m = 0.0;
  double y_m = 0.0;
  double heading_rad = 0.0;
  double speed_mps = 0.0;
  double turn_rate_radps = 0.0;
  std::uint64_t last_command_sequence = 0;
};

struct InputRecord {
  std::int64_t session_id = 0;
  std::int64_t client_sequence = 0;
  std::chrono::nanoseconds received_at{0};
  double client_time_ms = 0.0;
  double speed_mps = 0.0;
  double curvature_per_m = 0.0;
  std::string source;
};

struct EventRecord {
  std::int64_t session_id = 0;
  std::chrono::nanoseconds at{0};
  std::string kind;
  std::string detail;
};

// A laser fix, or (kind ground_truth) the simulated robot's true pose.
struct PoseRecord {
  enum class Kind : std::uint8_t { localization, ground_truth };
  Kind kind = Kind::localization;
  std::int64_t session_id = 0;
  std::uint64_t sequence = 0;
  std::chrono::nanoseconds measured_at{0};
  std::chrono::nanoseconds received_at{0};
  double x_m = 0.0;
  double y_m = 0.0;
  double heading_rad = 0.0;
  std::uint32_t collisions = 0;  // ground truth: contacts so far
};

// One haptic cycle while a device was connected (server clock).
struct HapticSampleRecord {
  using Vec = std::array<double, 3>;
  std::int64_t session_id = 0;
  std::chrono::nanoseconds at{0};
  std::uint64_t device_sequence = 0;
  Vec device_position_m{};
  Vec device_velocity_mps{};
  std::uint32_t buttons = 0;
  bool engaged = false;
  bool rotate_mode = false;
  Vec handle_position_m{};
  Vec environment_force_n{};
  Vec coupling_force_n{};
  double obstacle_fx_n = 0.0;
  double obstacle_fy_n = 0.0;
  std::uint32_t collision_points = 0;
  bool spin = false;
  double speed_mps = 0.0;
  double curvature_per_m = 0.0;
  double turn_rate_radps = 0.0;
};

struct TimeExchangeRecord {
  std::int64_t session_id = 0;
  std::chrono::nanoseconds request_sent{0};
  std::chrono::nanoseconds request_received{0};
  std::chrono::nanoseconds reply_sent{0};
  std::chrono::nanoseconds reply_received{0};
};

// Catching: an arm command sent (issued: server clock, exec: agent clock).
struct ArmCommandRecord {
  std::int64_t session_id = 0;
  std::uint64_t sequence = 0;
  std::chrono::nanoseconds issued_at{0};
  std::chrono::nanoseconds exec_at{0};
  std::string_view mode;  // operator_target, automatic, home (a literal)
  std::array<double, 3> target_m{};
};

// Catching: one operator target as received (before the intent stage and
// the walls), and the can's rim there with the can as at home.
struct ArmTargetRecord {
  std::int64_t session_id = 0;
  std::int64_t client_sequence = 0;
  std::chrono::nanoseconds received_at{0};
  double client_time_ms = 0.0;
  std::array<double, 3> base_m{};
  std::array<double, 3> rim_m{};
  std::string source;
};

// Catching: the arm as the agent measured it.
struct ArmStateRecord {
  std::int64_t session_id = 0;
  std::chrono::nanoseconds measured_at{0};  // agent clock
  std::chrono::nanoseconds received_at{0};
  std::array<double, 6> q_rad{};
  std::array<double, 6> qd_radps{};
  std::uint64_t last_command_sequence = 0;
  bool assisted = false;
  std::uint32_t throws_fired = 0;
  std::uint32_t last_throw_number = 0;
  std::string_view last_verdict = "none";  // none, caught, missed (a literal)
  double last_closest_m = 0.0;
};

// Catching: one ball EKF estimate as the agent sent it.
struct BallEstimateRecord {
  std::int64_t session_id = 0;
  std::chrono::nanoseconds estimate_at{0};  // agent clock
  std::chrono::nanoseconds received_at{0};
  std::uint32_t throw_number = 0;
  bool valid = false;
  bool in_flight = false;
  std::array<double, 3> position_m{};
  std::array<double, 3> velocity_mps{};
  std::array<double, 21> covariance{};  // upper triangle, row by row
};

// A session's provenance as it stands after a change (migration 0007): the
// whole row, written over the one before (the change itself is an event).
struct ProvenanceRecord {
  std::int64_t session_id = 0;
  std::chrono::nanoseconds at{0};  // server clock, since the Unix epoch
  std::string server_version;
  std::string config_sha256;  // hex, of the effective configuration as canonical JSON
  double tau_v_ms = 0.0;
  std::string link_json;     // the link settings, a JSON object
  std::string input_device;  // empty: none seen yet
  std::string stereo_mode;   // empty: no console has said
};

using Record = std::variant<CommandRecord, OdometryRecord, InputRecord, EventRecord, PoseRecord, TimeExchangeRecord,
                            HapticSampleRecord, ArmCommandRecord, ArmStateRecord, BallEstimateRecord, ProvenanceRecord,
                            ArmTargetRecord>;

}  // namespace leadtime::storage
