#include "server/session/driving_room.hpp"

#include <algorithm>
#include <cmath>

#include "server/session/agent_link.hpp"

namespace leadtime::server {

using std::chrono::nanoseconds;

namespace {

nanoseconds period_of(double rate_hz) {
  return std::chrono::duration_cast<nanoseconds>(std::chrono::duration<double>(1.0 / rate_hz));
}

predict::PredictorParams predictor_params(const ServerConfig& config) {
  predict::PredictorParams p;
  p.robot = config.robot;
  p.odometry_time_constant = config.odometry_filter;
  p.laser_time_constant = config.laser_filter;
  return p;
}

InputArbiterParams arbiter_params(const ServerConfig& config) {
  InputArbiterParams p;
  p.input_timeout = config.input_timeout;
  p.device_first = true;
  p.device_hold = std::chrono::duration_cast<nanoseconds>(config.haptics.device_timeout);
  return p;
}

bool moving(const drive::Command& c) noexcept {
  return c.speed_mps != 0.0 || c.mode == drive::Command::Mode::spin;
}

}  // namespace

DrivingRoom::DrivingRoom(std::uint32_t session_id, const ServerConfig& config, storage::RecordSink& records,
                         haptics::HapticChannels& haptics, nanoseconds start)
    : session_id_(session_id),
      config_(config),
      records_(records),
      haptics_(haptics),
      predictor_(std::make_unique<predict::SmithPredictor>(predictor_params(config))),
      arbiter_(session_id, arbiter_params(config), records),
      next_command_(start),
      monitor_(start) {
  predictor_->reset(start, config.virtual_delay, drive::State{});
  prediction_ = predictor_->prediction();
}

void DrivingRoom::record_event(nanoseconds now, const std::string& kind, const std::string& detail) {
  records_.record(storage::EventRecord{session_id_, now, kind, detail});
}

Admission DrivingRoom::on_drive_input(nanoseconds now, const OperatorInput& input) {
  if (arbiter_.console_input(now, input.source) == InputArbiter::Use::record_only) {
    // An engaged haptic device drives; other inputs are kept on record only.
    records_.record(storage::InputRecord{session_id_, input.sequence, now, input.client_time_ms,
                                         input.command.speed_mps, input.command.curvature_per_m, input.source});
    return Taken{};
  }
  input_command_ = input.command;
  input_command_.speed_mps =
      std::clamp(input.command.speed_mps, -config_.robot.max_speed_mps, config_.robot.max_speed_mps);
  input_command_.curvature_per_m =
      std::clamp(input.command.curvature_per_m, -config_.robot.max_curvature_per_m, config_.robot.max_curvature_per_m);
  records_.record(storage::InputRecord{session_id_, input.sequence, now, input.client_time_ms, input_command_.speed_mps,
                                       input_command_.curvature_per_m, input.source});
  return Taken{};
}

Admission DrivingRoom::on_arm_target(nanoseconds, const ArmTargetInput&) {
  return Admission::refused(Refused::wrong_room,
                            "an arm target is not for this session's room: a room with an arm takes \"arm_target\" "
                            "frames, a driving room \"input\" frames");
}

ThrowAdmission DrivingRoom::request_throw(nanoseconds) {
  return ThrowAdmission::refused(
      Refused::wrong_room, "session " + std::to_string(session_id_) +
                               " is in a room without an arm: throws are for a catching room (start the server with "
                               "a map that has an 'arm' line, such as shared/data/maps/catching.map)");
}

void DrivingRoom::on_handle(nanoseconds now, const haptics::HandleCommand& h) {
  if (!h.live) {
    // The device let go (dead-man released, bridge gone): a handle that no
    // longer drives must not leave its last command running until the timeout.
    if (arbiter_.device_released() && moving(input_command_)) {
      input_command_ = drive::Command{};
      record_event(now, "input_released", "haptic device no longer engaged: commanding a stop");
    }
    return;
  }
  // A device that drives is the operator's input, as a console's would be,
  // and while it is engaged it is the only one.
  arbiter_.device_input(now);
  input_command_ = h.command;
}

void DrivingRoom::send_command(nanoseconds now, AgentLink& link, const drive::Command& command) {
  // Executed τv from now, in the robot's clock.
  const nanoseconds exec_server = now + link.virtual_delay();
  const nanoseconds exec_agent = link.clock().to_agent(exec_server);
  const auto mode = command.mode == drive::Command::Mode::spin ? wire::CommandMode::spin : wire::CommandMode::arc;
  wire::DriveCommand d{exec_agent,
                       command.speed_mps,
                       command.curvature_per_m,
                       ++command_sequence_,
                       static_cast<std::uint8_t>(recent_count_),
                       mode,
                       command.turn_rate_radps,
                       recent_commands_};
  link.send(now, d);
  // Remembered for the next datagrams, which repeat it.
  std::copy_backward(recent_commands_.begin(), recent_commands_.end() - 1, recent_commands_.end());
  recent_commands_[0] = {command_sequence_,       exec_agent, command.speed_mps,
                         command.curvature_per_m, mode,       command.turn_rate_radps};
  recent_count_ = std::min(recent_count_ + 1, recent_commands_.size());
  // The model takes exactly what the robot will execute, when it will.
  (void)predictor_->on_command(exec_server, command);
  ++counters_.commands_sent;
  last_command_ = command;
  records_.record(storage::CommandRecord{session_id_, command_sequence_, now, exec_agent, command.speed_mps,
                                         command.curvature_per_m, mode == wire::CommandMode::spin,
                                         command.turn_rate_radps});
}

void DrivingRoom::advance(nanoseconds now, AgentLink& link) {
  if (predictor_->virtual_delay() != link.virtual_delay()) predictor_->set_virtual_delay(link.virtual_delay());
  // A wall clock stepped back must not leave commands waiting for the old future.
  if (next_command_ > now + std::chrono::seconds(1)) next_command_ = now;
  if (link.commanding()) {
    const nanoseconds period = period_of(config_.command_rate_hz);
    while (next_command_ <= now) {
      arbiter_.check_timeout(now);
      // A console that stopped talking must not leave the robot driving.
      send_command(now, link, arbiter_.live(now) ? input_command_ : drive::Command{});
      next_command_ += period;
      if (next_command_ + 4 * period < now) next_command_ = now + period;
    }
  } else {
    next_command_ = now;
  }
  predictor_->advance(now);
  prediction_ = predictor_->prediction();
  haptics_.prediction.publish(prediction_);
  monitor_.log(now, prediction_);
}

void DrivingRoom::stop(nanoseconds now, AgentLink& link) {
  send_command(now, link, drive::Command{});  // a stop, so the robot is not left on its last motion
}

void DrivingRoom::on_report(nanoseconds now, const wire::Datagram& d, const AgentLink& link) {
  if (const auto* odometry = std::get_if<wire::Odometry>(&d.payload)) {
    on_odometry(now, d.header, *odometry, link);
  } else if (const auto* fix = std::get_if<wire::Localization>(&d.payload)) {
    on_localization(now, d.header, *fix, link);
  } else if (const auto* truth = std::get_if<wire::GroundTruth>(&d.payload)) {
    on_ground_truth(now, *truth, link);
  }
  // Ball estimates and arm states are a catching site's: nothing here uses them.
}

void DrivingRoom::on_agent_restart(nanoseconds) {
  // Its odometry starts again from zero: measure the new frame afresh.
  newest_odometry_sequence_ = 0;
  predictor_->reset_measurements();
}

void DrivingRoom::on_odometry(nanoseconds now, const wire::Header& h, const wire::Odometry& o, const AgentLink& link) {
  records_.record(storage::OdometryRecord{session_id_, h.sequence, o.measured_at, now, o.x_m, o.y_m, o.heading_rad,
                                          o.speed_mps, o.turn_rate_radps, o.last_command_sequence});
  ++counters_.odometry_received;
  if (h.sequence <= newest_odometry_sequence_) return;  // a late one: recorded, not used
  newest_odometry_sequence_ = h.sequence;
  measured_ = o;
  if (!has_truth_) poses_.add(ReportedPose{o.measured_at, o.x_m, o.y_m, o.heading_rad, o.speed_mps, false, 0});
  counters_.watchdog_stop = (o.flags & wire::odometry_watchdog_stop) != 0;
  counters_.late_command_rate =
      o.commands_received > 0 ? static_cast<double>(o.commands_late) / static_cast<double>(o.commands_received) : 0.0;
  if (link.clock().synced()) {
    (void)predictor_->on_odometry(link.clock().to_server(o.measured_at),
                                  drive::State{o.x_m, o.y_m, o.heading_rad, o.speed_mps, o.turn_rate_radps});
  }
}

void DrivingRoom::on_localization(nanoseconds now, const wire::Header& h, const wire::Localization& fix,
                                  const AgentLink& link) {
  ++counters_.localizations_received;
  records_.record(storage::PoseRecord{storage::PoseRecord::Kind::localization, session_id_, h.sequence, fix.measured_at,
                                      now, fix.x_m, fix.y_m, fix.heading_rad});
  if (link.clock().synced()) {
    (void)predictor_->on_laser(link.clock().to_server(fix.measured_at), {fix.x_m, fix.y_m, fix.heading_rad});
  }
}

void DrivingRoom::on_ground_truth(nanoseconds now, const wire::GroundTruth& g, const AgentLink& link) {
  records_.record(storage::PoseRecord{storage::PoseRecord::Kind::ground_truth, session_id_, 0, g.measured_at, now,
                                      g.x_m, g.y_m, g.heading_rad, g.collisions});
  if (poses_.keeping() && (!has_truth_ || g.measured_at > truth_.measured_at)) {
    const double speed = has_truth_ ? std::hypot(g.x_m - truth_.x_m, g.y_m - truth_.y_m) /
                                          std::chrono::duration<double>(g.measured_at - truth_.measured_at).count()
                                    : 0.0;
    poses_.add(ReportedPose{g.measured_at, g.x_m, g.y_m, g.heading_rad, speed, true, g.collisions});
  }
  truth_ = g;
  has_truth_ = true;
  monitor_.on_truth(link.clock(), g);
}

void DrivingRoom::fill(nanoseconds, SessionSnapshot& s) const {
  s.prediction = prediction_;
  s.measured = measured_;
  s.has_ground_truth = has_truth_;
  s.ground_truth = truth_;
  s.prediction_error_samples = monitor_.samples();
  s.prediction_rms_error_m = monitor_.rms_m();
  s.command = last_command_;
  s.input_live = !arbiter_.timed_out();
  s.last_input_at = arbiter_.last_input_at();
  s.input_source = arbiter_.source();
  s.link.commands_sent = counters_.commands_sent;
  s.link.odometry_received = counters_.odometry_received;
  s.link.localizations_received = counters_.localizations_received;
  s.link.late_command_rate = counters_.late_command_rate;
  s.link.watchdog_stop = counters_.watchdog_stop;
}

}  // namespace leadtime::server
