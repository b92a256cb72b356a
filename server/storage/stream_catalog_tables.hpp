#pragma once

// Every recorded table's descriptor (stream_catalog.hpp), each column of a
// table the recorder writes paired with the record member it is written
// from (record_columns.hpp, records.hpp); then all of them in one array, in
// the data dictionary's order (docs/data_dictionary.csv): the tables of
// sessions first, then the streams in the export's order. A new stream is
// a descriptor here, a line in that array and a migration creating its
// table (docs/export.md lists the rest).

#include <cstddef>
#include <string_view>

#include "server/storage/record_columns.hpp"
#include "server/storage/records.hpp"
#include "server/storage/stream_catalog.hpp"

namespace leadtime::storage::catalog {

using enum SqlType;
using enum Clock;

// The tables of a session as a whole: the sessions themselves (written by
// server/session/session_registry.cpp), each one's provenance
// (migrations/0007_provenance.sql) and its events.

inline constexpr ColumnSpec sessions_columns[] = {
    {"id", integer, "", none, "The teleoperation session's id; every stream's session_id"},
    {"name", text, "", none, "Its name"},
    {"kind", text, "", none, "driving or catching"},
    {"agent", text, "", none, "HOST:PORT of the robot agent it drove"},
    {"status", text, "", none, "active or ended"},
    {"virtual_delay_ms", real, "ms", none, "The virtual delay tau_v it started with (time from issue to execution)"},
    {"created_at", text, units::iso_utc, server, "When the session started"},
    {"ended_at", text, units::iso_utc, server, "When it ended; empty while active"},
};
inline constexpr TableSpec sessions{.name = "sessions",
                                    .what = "the teleoperation sessions",
                                    .columns = sessions_columns,
                                    .write = Write::none,
                                    .time_column = {},  // not a stream
                                    .order_by = "id"};

inline constexpr RecordColumn<ProvenanceRecord> session_provenance_columns[] = {
    {"session_id", member<&ProvenanceRecord::session_id>, integer, "", none,
     "The teleoperation session this provenance is of"},
    {"server_version", member<&ProvenanceRecord::server_version>, text, "", none,
     "The leadtime-server version that ran the session"},
    {"config_sha256", member<&ProvenanceRecord::config_sha256>, text, "", none,
     "Hex SHA-256 of the server's effective configuration as canonical JSON (same settings, same hash)"},
    {"tau_v_ms", member<&ProvenanceRecord::tau_v_ms>, real, "ms", none,
     "The virtual delay τv at the session's start (adaptive: where it started)"},
    {"link", member<&ProvenanceRecord::link_json>, text, "", none,
     "The link settings as JSON: agent address, rates [Hz], timeouts [ms], τv policy, emulated links"},
    {"input_device", text_or_null<&ProvenanceRecord::input_device>, text, "", none,
     "The operator's input device last seen: a console input's source or the haptic bridge's device; empty: none yet"},
    {"stereo_mode", text_or_null<&ProvenanceRecord::stereo_mode>, text, "", none,
     "The console's stereo mode last reported: mono, anaglyph, side-by-side, cross-eyed, top-bottom or xr; empty: none "
     "yet"},
    {"recorded_at", member<&ProvenanceRecord::at>, text, units::iso_utc, server,
     "When this state was taken (the history is in events of kind provenance)",
     "strftime('%Y-%m-%dT%H:%M:%fZ', ? / 1e9, 'unixepoch')"},
};
inline constexpr auto session_provenance_specs = column_specs(session_provenance_columns);
inline constexpr TableSpec session_provenance{.name = "session_provenance",
                                              .what = "each session's provenance: what ran it and how it was set up",
                                              .columns = session_provenance_specs,
                                              .write = Write::update_first,
                                              .time_column = {},  // not a stream
                                              .order_by = "session_id, rowid"};

inline constexpr RecordColumn<EventRecord> events_columns[] = {
    {"session_id", member<&EventRecord::session_id>, integer, "", none, "The session (sessions.id)"},
    {"at_ns", member<&EventRecord::at>, integer, units::epoch_ns, server, "When it happened"},
    {"kind", member<&EventRecord::kind>, text, "", none,
     "session_started, session_ended, link_up, link_down, input_live, input_timeout, bridge_attached, throw_requested, "
     "throw_outcome, ..."},
    {"detail", member<&EventRecord::detail>, text, "", none, "What else is known about it"},
};
inline constexpr auto events_specs = column_specs(events_columns);
inline constexpr TableSpec events{.name = "events",
                                  .what = "session events (collisions, throws, provenance, ...)",
                                  .columns = events_specs,
                                  .write = Write::insert,
                                  .time_column = "at_ns",
                                  .order_by = "at_ns"};

// The driving streams (thesis ch. 3): commands sent, what came back from the
// robot, the operator's inputs, the clock sync exchanges and every haptic
// cycle.

inline constexpr RecordColumn<CommandRecord> commands_columns[] = {
    {"session_id", member<&CommandRecord::session_id>, integer, "", none, "The session (sessions.id)"},
    {"seq", member<&CommandRecord::sequence>, integer, "", none, "Command sequence number"},
    {"issued_at_ns", member<&CommandRecord::issued_at>, integer, units::epoch_ns, server, "When the server issued it"},
    {"exec_at_ns", member<&CommandRecord::exec_at>, integer, units::epoch_ns, agent,
     "When the robot is to execute it (issue time plus the virtual delay, in the agent's clock)"},
    {"speed_mps", member<&CommandRecord::speed_mps>, real, "m/s", none, "Commanded forward speed"},
    {"curvature_per_m", member<&CommandRecord::curvature_per_m>, real, "1/m", none,
     "Commanded path curvature (arc mode)"},
    {"mode", drive_mode<&CommandRecord::spin>, text, "", none, "arc, or spin (a turn on the spot at turn_rate_radps)"},
    {"turn_rate_radps", member<&CommandRecord::turn_rate_radps>, real, "rad/s", none,
     "Commanded turn rate (spin mode)"},
};
inline constexpr auto commands_specs = column_specs(commands_columns);
inline constexpr TableSpec commands{.name = "commands",
                                    .what = "drive commands sent to the agent",
                                    .columns = commands_specs,
                                    .write = Write::replace,
                                    .time_column = "issued_at_ns",
                                    .order_by = "seq"};

inline constexpr RecordColumn<OdometryRecord> odometry_columns[] = {
    {"session_id", member<&OdometryRecord::session_id>, integer, "", none, "The session (sessions.id)"},
    {"seq", member<&OdometryRecord::sequence>, integer, "", none, "The agent's datagram sequence number"},
    {"measured_at_ns", member<&OdometryRecord::measured_at>, integer, units::epoch_ns, agent,
     "When the robot measured it"},
    {"received_at_ns", member<&OdometryRecord::received_at>, integer, units::epoch_ns, server,
     "When the server received it"},
    {"x_m", member<&OdometryRecord::x_m>, real, "m", none, "Position x in the site's frame"},
    {"y_m", member<&OdometryRecord::y_m>, real, "m", none, "Position y in the site's frame"},
    {"heading_rad", member<&OdometryRecord::heading_rad>, real, "rad", none, "Heading, counter-clockwise from x"},
    {"speed_mps", member<&OdometryRecord::speed_mps>, real, "m/s", none, "Measured forward speed"},
    {"turn_rate_radps", member<&OdometryRecord::turn_rate_radps>, real, "rad/s", none, "Measured turn rate"},
    {"last_command_seq", member<&OdometryRecord::last_command_sequence>, integer, "", none,
     "The last command the robot had executed (commands.seq)"},
};
inline constexpr auto odometry_specs = column_specs(odometry_columns);
inline constexpr TableSpec odometry{.name = "odometry",
                                    .what = "the robot's odometry as received",
                                    .columns = odometry_specs,
                                    .write = Write::insert,
                                    .time_column = "received_at_ns",
                                    .order_by = "measured_at_ns"};

inline constexpr RecordColumn<InputRecord> operator_inputs_columns[] = {
    {"session_id", member<&InputRecord::session_id>, integer, "", none, "The session (sessions.id)"},
    {"client_seq", member<&InputRecord::client_sequence>, integer, "", none, "The console's sequence number"},
    {"received_at_ns", member<&InputRecord::received_at>, integer, units::epoch_ns, server,
     "When the server received it"},
    {"client_time_ms", member<&InputRecord::client_time_ms>, real, "ms", console,
     "The console's own time stamp (performance.now)"},
    {"speed_mps", member<&InputRecord::speed_mps>, real, "m/s", none, "Requested forward speed"},
    {"curvature_per_m", member<&InputRecord::curvature_per_m>, real, "1/m", none, "Requested path curvature"},
    {"source", member<&InputRecord::source>, text, "", none, "The input device (keyboard, gamepad, haptic, ...)"},
};
inline constexpr auto operator_inputs_specs = column_specs(operator_inputs_columns);
inline constexpr TableSpec operator_inputs{.name = "operator_inputs",
                                           .what = "the console's inputs as received",
                                           .columns = operator_inputs_specs,
                                           .write = Write::insert,
                                           .time_column = "received_at_ns",
                                           .order_by = "received_at_ns"};

inline constexpr RecordColumn<PoseRecord> localizations_columns[] = {
    {"session_id", member<&PoseRecord::session_id>, integer, "", none, "The session (sessions.id)"},
    {"seq", member<&PoseRecord::sequence>, integer, "", none, "The agent's datagram sequence number"},
    {"measured_at_ns", member<&PoseRecord::measured_at>, integer, units::epoch_ns, agent,
     "When the laser fix was measured"},
    {"received_at_ns", member<&PoseRecord::received_at>, integer, units::epoch_ns, server,
     "When the server received it"},
    {"x_m", member<&PoseRecord::x_m>, real, "m", none, "Position x of the fix"},
    {"y_m", member<&PoseRecord::y_m>, real, "m", none, "Position y of the fix"},
    {"heading_rad", member<&PoseRecord::heading_rad>, real, "rad", none, "Heading of the fix"},
};
inline constexpr auto localizations_specs = column_specs(localizations_columns);
inline constexpr TableSpec localizations{.name = "localizations",
                                         .what = "laser localization fixes as received",
                                         .columns = localizations_specs,
                                         .write = Write::insert,
                                         .time_column = "received_at_ns",
                                         .order_by = "measured_at_ns"};

inline constexpr RecordColumn<PoseRecord> ground_truth_columns[] = {
    {"session_id", member<&PoseRecord::session_id>, integer, "", none, "The session (sessions.id)"},
    {"measured_at_ns", member<&PoseRecord::measured_at>, integer, units::epoch_ns, agent,
     "SIMULATION ONLY: when the simulated robot was there"},
    {"x_m", member<&PoseRecord::x_m>, real, "m", none, "SIMULATION ONLY: true position x"},
    {"y_m", member<&PoseRecord::y_m>, real, "m", none, "SIMULATION ONLY: true position y"},
    {"heading_rad", member<&PoseRecord::heading_rad>, real, "rad", none, "SIMULATION ONLY: true heading"},
    {"collisions", member<&PoseRecord::collisions>, integer, "", none, "SIMULATION ONLY: contacts so far"},
};
inline constexpr auto ground_truth_specs = column_specs(ground_truth_columns);
inline constexpr TableSpec ground_truth{.name = "ground_truth",
                                        .what = "the simulated robot's true pose (agent clock)",
                                        .columns = ground_truth_specs,
                                        .write = Write::insert,
                                        .time_column = "measured_at_ns",
                                        .order_by = "measured_at_ns"};

inline constexpr RecordColumn<TimeExchangeRecord> time_exchanges_columns[] = {
    {"session_id", member<&TimeExchangeRecord::session_id>, integer, "", none, "The session (sessions.id)"},
    {"request_sent_ns", member<&TimeExchangeRecord::request_sent>, integer, units::epoch_ns, server,
     "t1: the server sent the sync request"},
    {"request_received_ns", member<&TimeExchangeRecord::request_received>, integer, units::epoch_ns, agent,
     "t2: the agent received it"},
    {"reply_sent_ns", member<&TimeExchangeRecord::reply_sent>, integer, units::epoch_ns, agent,
     "t3: the agent replied"},
    {"reply_received_ns", member<&TimeExchangeRecord::reply_received>, integer, units::epoch_ns, server,
     "t4: the server received the reply"},
};
inline constexpr auto time_exchanges_specs = column_specs(time_exchanges_columns);
inline constexpr TableSpec time_exchanges{.name = "time_exchanges",
                                          .what = "clock synchronisation exchanges",
                                          .columns = time_exchanges_specs,
                                          .write = Write::insert,
                                          .time_column = "request_sent_ns",
                                          .order_by = "request_sent_ns"};

inline constexpr RecordColumn<HapticSampleRecord> haptic_samples_columns[] = {
    {"session_id", member<&HapticSampleRecord::session_id>, integer, "", none, "The session (sessions.id)"},
    {"at_ns", member<&HapticSampleRecord::at>, integer, units::epoch_ns, server, "The haptic cycle's time"},
    {"device_seq", member<&HapticSampleRecord::device_sequence>, integer, "", none,
     "The device sample's sequence number"},
    {"device_x_m", element<&HapticSampleRecord::device_position_m, 0>, real, "m", none,
     "Device position x (device frame: x right, y away from the operator, z up)"},
    {"device_y_m", element<&HapticSampleRecord::device_position_m, 1>, real, "m", none, "Device position y"},
    {"device_z_m", element<&HapticSampleRecord::device_position_m, 2>, real, "m", none, "Device position z"},
    {"device_vx_mps", element<&HapticSampleRecord::device_velocity_mps, 0>, real, "m/s", none, "Device velocity x"},
    {"device_vy_mps", element<&HapticSampleRecord::device_velocity_mps, 1>, real, "m/s", none, "Device velocity y"},
    {"device_vz_mps", element<&HapticSampleRecord::device_velocity_mps, 2>, real, "m/s", none, "Device velocity z"},
    {"buttons", member<&HapticSampleRecord::buttons>, integer, "bit mask", none, "The device's buttons pressed"},
    {"engaged", member<&HapticSampleRecord::engaged>, integer, "0/1", none,
     "1 while the operator holds the device engaged"},
    {"rotate_mode", member<&HapticSampleRecord::rotate_mode>, integer, "0/1", none, "1 while turning on the spot"},
    {"handle_x_m", element<&HapticSampleRecord::handle_position_m, 0>, real, "m", none,
     "The server's virtual handle, x"},
    {"handle_y_m", element<&HapticSampleRecord::handle_position_m, 1>, real, "m", none, "The virtual handle, y"},
    {"handle_z_m", element<&HapticSampleRecord::handle_position_m, 2>, real, "m", none, "The virtual handle, z"},
    {"environment_fx_n", element<&HapticSampleRecord::environment_force_n, 0>, real, "N", none,
     "Force of the environment on the handle, x"},
    {"environment_fy_n", element<&HapticSampleRecord::environment_force_n, 1>, real, "N", none,
     "Force of the environment, y"},
    {"environment_fz_n", element<&HapticSampleRecord::environment_force_n, 2>, real, "N", none,
     "Force of the environment, z"},
    {"coupling_fx_n", element<&HapticSampleRecord::coupling_force_n, 0>, real, "N", none,
     "Virtual coupling force sent to the device, x"},
    {"coupling_fy_n", element<&HapticSampleRecord::coupling_force_n, 1>, real, "N", none, "Virtual coupling force, y"},
    {"coupling_fz_n", element<&HapticSampleRecord::coupling_force_n, 2>, real, "N", none, "Virtual coupling force, z"},
    {"obstacle_fx_n", member<&HapticSampleRecord::obstacle_fx_n>, real, "N", none, "Obstacle force (eq. 3.6-3.8), x"},
    {"obstacle_fy_n", member<&HapticSampleRecord::obstacle_fy_n>, real, "N", none, "Obstacle force, y"},
    {"collision_points", member<&HapticSampleRecord::collision_points>, integer, "", none,
     "Points of the predicted path in collision"},
    {"mode", drive_mode<&HapticSampleRecord::spin>, text, "", none, "The command given: arc or spin"},
    {"speed_mps", member<&HapticSampleRecord::speed_mps>, real, "m/s", none, "Commanded forward speed"},
    {"curvature_per_m", member<&HapticSampleRecord::curvature_per_m>, real, "1/m", none, "Commanded path curvature"},
    {"turn_rate_radps", member<&HapticSampleRecord::turn_rate_radps>, real, "rad/s", none,
     "Commanded turn rate (spin)"},
};
inline constexpr auto haptic_samples_specs = column_specs(haptic_samples_columns);
inline constexpr TableSpec haptic_samples{.name = "haptic_samples",
                                          .what = "every haptic cycle: device, handle, forces, command",
                                          .columns = haptic_samples_specs,
                                          .write = Write::insert,
                                          .time_column = "at_ns",
                                          .order_by = "at_ns"};

// The catching streams (thesis ch. 4): arm commands sent, the operator's
// targets, the arm as measured and the ball EKF's estimates.

inline constexpr RecordColumn<ArmCommandRecord> arm_commands_columns[] = {
    {"session_id", member<&ArmCommandRecord::session_id>, integer, "", none, "The session (sessions.id)"},
    {"seq", member<&ArmCommandRecord::sequence>, integer, "", none, "Arm command sequence number"},
    {"issued_at_ns", member<&ArmCommandRecord::issued_at>, integer, units::epoch_ns, server,
     "When the server issued it"},
    {"exec_at_ns", member<&ArmCommandRecord::exec_at>, integer, units::epoch_ns, agent,
     "When the arm is to execute it"},
    {"mode", member<&ArmCommandRecord::mode>, text, "", none, "operator_target, automatic or home"},
    {"target_x_m", element<&ArmCommandRecord::target_m, 0>, real, "m", none,
     "Target of the can's base, x (catching room frame), bounded by the virtual walls"},
    {"target_y_m", element<&ArmCommandRecord::target_m, 1>, real, "m", none, "Target y"},
    {"target_z_m", element<&ArmCommandRecord::target_m, 2>, real, "m", none, "Target z"},
};
inline constexpr auto arm_commands_specs = column_specs(arm_commands_columns);
inline constexpr TableSpec arm_commands{.name = "arm_commands",
                                        .what = "arm commands sent to the catching site",
                                        .columns = arm_commands_specs,
                                        .write = Write::replace,
                                        .time_column = "issued_at_ns",
                                        .order_by = "seq"};

inline constexpr RecordColumn<ArmTargetRecord> arm_targets_columns[] = {
    {"session_id", member<&ArmTargetRecord::session_id>, integer, "", none, "The session (sessions.id)"},
    {"client_seq", member<&ArmTargetRecord::client_sequence>, integer, "", none,
     "The input's sequence number (0 for the haptic device)"},
    {"received_at_ns", member<&ArmTargetRecord::received_at>, integer, units::epoch_ns, server,
     "When the server received the target"},
    {"client_time_ms", member<&ArmTargetRecord::client_time_ms>, real, "ms", console,
     "The console's own time stamp (0 for the haptic device)"},
    {"base_x_m", element<&ArmTargetRecord::base_m, 0>, real, "m", none,
     "The operator's target for the can's base, x (catching room frame), before the intent stage and the virtual "
     "walls"},
    {"base_y_m", element<&ArmTargetRecord::base_m, 1>, real, "m", none, "Target y"},
    {"base_z_m", element<&ArmTargetRecord::base_m, 2>, real, "m", none, "Target z"},
    {"rim_x_m", element<&ArmTargetRecord::rim_m, 0>, real, "m", none,
     "The can's rim at that target with the can as at home, x: the point compared with the ball's path (intent "
     "detection, analyses)"},
    {"rim_y_m", element<&ArmTargetRecord::rim_m, 1>, real, "m", none, "Rim y"},
    {"rim_z_m", element<&ArmTargetRecord::rim_m, 2>, real, "m", none, "Rim z"},
    {"source", member<&ArmTargetRecord::source>, text, "", none,
     "Which input sent it: keyboard, pad, gamepad, xr, haptic, touch, script or synthetic (leadtime-subject, a "
     "simulated operator)"},
};
inline constexpr auto arm_targets_specs = column_specs(arm_targets_columns);
inline constexpr TableSpec arm_targets{.name = "arm_targets",
                                       .what = "the operator's arm targets as received (can base and rim)",
                                       .columns = arm_targets_specs,
                                       .write = Write::insert,
                                       .time_column = "received_at_ns",
                                       .order_by = "received_at_ns"};

inline constexpr RecordColumn<ArmStateRecord> arm_states_columns[] = {
    {"session_id", member<&ArmStateRecord::session_id>, integer, "", none, "The session (sessions.id)"},
    {"measured_at_ns", member<&ArmStateRecord::measured_at>, integer, units::epoch_ns, agent,
     "When the arm was measured"},
    {"received_at_ns", member<&ArmStateRecord::received_at>, integer, units::epoch_ns, server,
     "When the server received it"},
    {"q1_rad", element<&ArmStateRecord::q_rad, 0>, real, "rad", none, "Joint 1 angle"},
    {"q2_rad", element<&ArmStateRecord::q_rad, 1>, real, "rad", none, "Joint 2 angle"},
    {"q3_rad", element<&ArmStateRecord::q_rad, 2>, real, "rad", none, "Joint 3 angle"},
    {"q4_rad", element<&ArmStateRecord::q_rad, 3>, real, "rad", none, "Joint 4 angle"},
    {"q5_rad", element<&ArmStateRecord::q_rad, 4>, real, "rad", none, "Joint 5 angle"},
    {"q6_rad", element<&ArmStateRecord::q_rad, 5>, real, "rad", none, "Joint 6 angle"},
    {"qd1_radps", element<&ArmStateRecord::qd_radps, 0>, real, "rad/s", none, "Joint 1 velocity"},
    {"qd2_radps", element<&ArmStateRecord::qd_radps, 1>, real, "rad/s", none, "Joint 2 velocity"},
    {"qd3_radps", element<&ArmStateRecord::qd_radps, 2>, real, "rad/s", none, "Joint 3 velocity"},
    {"qd4_radps", element<&ArmStateRecord::qd_radps, 3>, real, "rad/s", none, "Joint 4 velocity"},
    {"qd5_radps", element<&ArmStateRecord::qd_radps, 4>, real, "rad/s", none, "Joint 5 velocity"},
    {"qd6_radps", element<&ArmStateRecord::qd_radps, 5>, real, "rad/s", none, "Joint 6 velocity"},
    {"last_command_seq", member<&ArmStateRecord::last_command_sequence>, integer, "", none,
     "The last arm command executed (arm_commands.seq)"},
    {"assisted", member<&ArmStateRecord::assisted>, integer, "0/1", none, "1 while automatic catching moves the arm"},
    {"throws_fired", member<&ArmStateRecord::throws_fired>, integer, "", none, "Throws the launcher has fired so far"},
    {"last_throw_number", member<&ArmStateRecord::last_throw_number>, integer, "", none, "The newest finished throw"},
    {"last_verdict", member<&ArmStateRecord::last_verdict>, text, "", none,
     "none, caught or missed: the newest finished throw's outcome"},
    {"last_closest_m", member<&ArmStateRecord::last_closest_m>, real, "m", none,
     "The newest finished throw's closest distance to the can"},
};
inline constexpr auto arm_states_specs = column_specs(arm_states_columns);
inline constexpr TableSpec arm_states{.name = "arm_states",
                                      .what = "the arm's measured joints and throw outcomes as received",
                                      .columns = arm_states_specs,
                                      .write = Write::insert,
                                      .time_column = "received_at_ns",
                                      .order_by = "measured_at_ns"};

inline constexpr RecordColumn<BallEstimateRecord> ball_estimates_columns[] = {
    {"session_id", member<&BallEstimateRecord::session_id>, integer, "", none, "The session (sessions.id)"},
    {"estimate_at_ns", member<&BallEstimateRecord::estimate_at>, integer, units::epoch_ns, agent,
     "Time of the ball EKF's estimate"},
    {"received_at_ns", member<&BallEstimateRecord::received_at>, integer, units::epoch_ns, server,
     "When the server received it"},
    {"throw_number", member<&BallEstimateRecord::throw_number>, integer, "", none, "The throw the ball belongs to"},
    {"valid", member<&BallEstimateRecord::valid>, integer, "0/1", none, "1 when the filter has an estimate"},
    {"in_flight", member<&BallEstimateRecord::in_flight>, integer, "0/1", none, "1 while the ball flies"},
    {"x_m", element<&BallEstimateRecord::position_m, 0>, real, "m", none, "Ball position x (catching room frame)"},
    {"y_m", element<&BallEstimateRecord::position_m, 1>, real, "m", none, "Ball position y"},
    {"z_m", element<&BallEstimateRecord::position_m, 2>, real, "m", none, "Ball position z"},
    {"vx_mps", element<&BallEstimateRecord::velocity_mps, 0>, real, "m/s", none, "Ball velocity x"},
    {"vy_mps", element<&BallEstimateRecord::velocity_mps, 1>, real, "m/s", none, "Ball velocity y"},
    {"vz_mps", element<&BallEstimateRecord::velocity_mps, 2>, real, "m/s", none, "Ball velocity z"},
    {"cov_11", element<&BallEstimateRecord::covariance, 0>, real, "m^2", none,
     "Covariance of the state [position; velocity], row 1 column 1 (x, x)"},
    {"cov_12", element<&BallEstimateRecord::covariance, 1>, real, "m^2", none, "Covariance (x, y)"},
    {"cov_13", element<&BallEstimateRecord::covariance, 2>, real, "m^2", none, "Covariance (x, z)"},
    {"cov_14", element<&BallEstimateRecord::covariance, 3>, real, "m^2/s", none, "Covariance (x, vx)"},
    {"cov_15", element<&BallEstimateRecord::covariance, 4>, real, "m^2/s", none, "Covariance (x, vy)"},
    {"cov_16", element<&BallEstimateRecord::covariance, 5>, real, "m^2/s", none, "Covariance (x, vz)"},
    {"cov_22", element<&BallEstimateRecord::covariance, 6>, real, "m^2", none, "Covariance (y, y)"},
    {"cov_23", element<&BallEstimateRecord::covariance, 7>, real, "m^2", none, "Covariance (y, z)"},
    {"cov_24", element<&BallEstimateRecord::covariance, 8>, real, "m^2/s", none, "Covariance (y, vx)"},
    {"cov_25", element<&BallEstimateRecord::covariance, 9>, real, "m^2/s", none, "Covariance (y, vy)"},
    {"cov_26", element<&BallEstimateRecord::covariance, 10>, real, "m^2/s", none, "Covariance (y, vz)"},
    {"cov_33", element<&BallEstimateRecord::covariance, 11>, real, "m^2", none, "Covariance (z, z)"},
    {"cov_34", element<&BallEstimateRecord::covariance, 12>, real, "m^2/s", none, "Covariance (z, vx)"},
    {"cov_35", element<&BallEstimateRecord::covariance, 13>, real, "m^2/s", none, "Covariance (z, vy)"},
    {"cov_36", element<&BallEstimateRecord::covariance, 14>, real, "m^2/s", none, "Covariance (z, vz)"},
    {"cov_44", element<&BallEstimateRecord::covariance, 15>, real, "m^2/s^2", none, "Covariance (vx, vx)"},
    {"cov_45", element<&BallEstimateRecord::covariance, 16>, real, "m^2/s^2", none, "Covariance (vx, vy)"},
    {"cov_46", element<&BallEstimateRecord::covariance, 17>, real, "m^2/s^2", none, "Covariance (vx, vz)"},
    {"cov_55", element<&BallEstimateRecord::covariance, 18>, real, "m^2/s^2", none, "Covariance (vy, vy)"},
    {"cov_56", element<&BallEstimateRecord::covariance, 19>, real, "m^2/s^2", none, "Covariance (vy, vz)"},
    {"cov_66", element<&BallEstimateRecord::covariance, 20>, real, "m^2/s^2", none, "Covariance (vz, vz)"},
};
inline constexpr auto ball_estimates_specs = column_specs(ball_estimates_columns);
inline constexpr TableSpec ball_estimates{.name = "ball_estimates",
                                          .what = "the ball EKF's estimates as received",
                                          .columns = ball_estimates_specs,
                                          .write = Write::insert,
                                          .time_column = "received_at_ns",
                                          .order_by = "estimate_at_ns"};

inline constexpr TableSpec all_tables[] = {
    sessions,     session_provenance, commands,       odometry,     operator_inputs, events,     localizations,
    ground_truth, time_exchanges,     haptic_samples, arm_commands, arm_targets,     arm_states, ball_estimates,
};
inline constexpr std::size_t session_table_count = 2;  // sessions and session_provenance, first

// What is wrong with a descriptor, in a line; empty when nothing is: every
// column named once, with a meaning; a time column that is a column, an
// integer count of nanoseconds on the server's or the agent's clock.
[[nodiscard]] constexpr std::string_view descriptor_problem(const TableSpec& t) noexcept {
  if (t.name.empty() || t.columns.empty()) return "a table needs a name and columns";
  for (std::size_t i = 0; i < t.columns.size(); ++i) {
    const ColumnSpec& c = t.columns[i];
    if (c.name.empty() || c.meaning.empty()) return "every column needs a name and a meaning";
    for (std::size_t j = 0; j < i; ++j) {
      if (t.columns[j].name == c.name) return "a column is named twice";
    }
    const bool time = c.unit == units::epoch_ns;
    if (time && (c.type != SqlType::integer || c.clock == Clock::none)) {
      return "a time in ns since the Unix epoch is an INTEGER on a clock";
    }
  }
  if (t.time_column.empty()) return {};
  for (const ColumnSpec& c : t.columns) {
    if (c.name != t.time_column) continue;
    if (c.unit != units::epoch_ns || (c.clock != Clock::server && c.clock != Clock::agent)) {
      return "the time column is not a server or agent time in ns since the Unix epoch";
    }
    return {};
  }
  return "the time column is not one of the columns";
}

}  // namespace leadtime::storage::catalog
