#include "server/session/session_core.hpp"

#include <algorithm>
#include <cmath>

namespace leadtime::server {

using std::chrono::nanoseconds;

namespace {

nanoseconds period_of(double rate_hz) {
  return std::chrono::duration_cast<nanoseconds>(std::chrono::duration<double>(1.0 / rate_hz));
}

// Clock sync runs fast until it has a few exchanges, then settles.
constexpr nanoseconds fast_time_sync_period = std::chrono::milliseconds(50);
constexpr std::size_t fast_time_sync_exchanges = 16;
constexpr nanoseconds prediction_log_period = std::chrono::milliseconds(10);

CatchingParams catching_params(const ServerConfig& config) {
  CatchingParams p;
  // An arm target times out as a drive input does.
  p.input_timeout = config.input_timeout;
  p.informed = config.catching.informed;
  return p;
}

}  // namespace

SessionCore::SessionCore(std::uint32_t session_id, const ServerConfig& config, const wire::LinkKey& key,
                         storage::RecordSink& records, haptics::HapticChannels& haptics, nanoseconds start,
                         const std::optional<models::ArmPlacement>& arm)
    : session_id_(session_id),
      config_(config),
      records_(records),
      receiver_(key, session_id),
      // Numbered from the clock, so a restarted server's numbers still grow
      // past the agent's replay window.
      outbox_(key, static_cast<std::uint64_t>(std::max(nanoseconds{0}, start).count())),
      haptics_(haptics),
      catching_(arm ? std::make_unique<CatchingLink>(session_id, *arm, catching_params(config), records, start,
                                                     config.virtual_delay)
                    : nullptr),
      virtual_delay_(config.virtual_delay),
      next_command_(start),
      next_time_request_(start),
      next_prediction_log_(start) {
  prediction_.time = start + virtual_delay_;
}

void SessionCore::to_predictor(const haptics::PredictorEvent& e) noexcept {
  if (!haptics_.predictor_events.try_push(e)) {
    ++events_dropped_;
    haptics_.events_dropped.fetch_add(1, std::memory_order_relaxed);
  }
}

void SessionCore::set_virtual_delay(nanoseconds virtual_delay) noexcept {
  virtual_delay_ = virtual_delay;
  haptics::PredictorEvent e;
  e.kind = haptics::PredictorEvent::Kind::virtual_delay;
  e.virtual_delay = virtual_delay;
  to_predictor(e);
}

void SessionCore::record_haptic_samples() {
  const auto vec = [](const bridge_wire::Vec3& v) { return storage::HapticSampleRecord::Vec{v.x, v.y, v.z}; };
  haptics::HapticSample h;
  while (haptics_.samples.try_pop(h)) {
    storage::HapticSampleRecord r;
    r.session_id = session_id_;
    r.at = h.time;
    r.device_sequence = h.device_sequence;
    r.device_position_m = vec(h.device_position_m);
    r.device_velocity_mps = vec(h.device_velocity_mps);
    r.buttons = h.buttons;
    r.engaged = h.engaged;
    r.rotate_mode = h.rotate_mode;
    r.handle_position_m = vec(h.handle_position_m);
    r.environment_force_n = vec(h.environment_force_n);
    r.coupling_force_n = vec(h.coupling_force_n);
    r.obstacle_fx_n = h.obstacle_fx_n;
    r.obstacle_fy_n = h.obstacle_fy_n;
    r.collision_points = h.collision_points;
    r.spin = h.command.mode == drive::Command::Mode::spin;
    r.speed_mps = h.command.speed_mps;
    r.curvature_per_m = h.command.curvature_per_m;
    r.turn_rate_radps = h.command.turn_rate_radps;
    records_.record(std::move(r));
  }
}

void SessionCore::take_handle_command(nanoseconds now) {
  haptics::HandleCommand h;
  if (!haptics_.command.take(h) || stopped_) return;
  if (catching_) {
    // The handle commands the can's base while engaged; let go, the target
    // times out and automatic catching takes the arm back.
    if (h.live && h.arm) {
      ArmTargetInput target;
      target.base_m = Eigen::Vector3d(h.arm_target_m.x, h.arm_target_m.y, h.arm_target_m.z);
      target.source = "haptic";
      catching_->on_arm_target(now, target);
    }
    return;
  }
  if (!h.live) {
    haptic_live_until_ = nanoseconds::min();
    // The device let go (dead-man released, bridge gone): a handle that no
    // longer drives must not leave its last command running until the timeout.
    if (input_.source == "haptic" && !input_timed_out_ && (input_.command.speed_mps != 0.0 ||
                                                           input_.command.mode == drive::Command::Mode::spin)) {
      input_.command = drive::Command{};
      record_event(now, "input_released", "haptic device no longer engaged: commanding a stop");
    }
    return;
  }
  // A device that drives is the operator's input, as a console's would be,
  // and while it is engaged it is the only one.
  haptic_live_until_ = now + std::chrono::duration_cast<nanoseconds>(config_.haptics.device_timeout);
  input_.command = h.command;
  input_.sequence = 0;
  input_.client_time_ms = 0.0;
  input_.source = "haptic";
  last_input_at_ = now;
  if (input_timed_out_) {
    input_timed_out_ = false;
    record_event(now, "input_live", "haptic");
  }
}

InputVerdict SessionCore::on_input(nanoseconds now, const OperatorInput& input) {
  if (stopped_) return InputVerdict::session_ended;
  if (catching_) return InputVerdict::wrong_room;
  if (now < haptic_live_until_) {
    // An engaged haptic device drives; other inputs are kept on record only.
    records_.record(storage::InputRecord{session_id_, input.sequence, now, input.client_time_ms,
                                         input.command.speed_mps, input.command.curvature_per_m, input.source});
    return InputVerdict::taken;
  }
  input_ = input;
  input_.command.speed_mps = std::clamp(input.command.speed_mps, -config_.robot.max_speed_mps, config_.robot.max_speed_mps);
  input_.command.curvature_per_m =
      std::clamp(input.command.curvature_per_m, -config_.robot.max_curvature_per_m, config_.robot.max_curvature_per_m);
  last_input_at_ = now;
  if (input_timed_out_) {
    input_timed_out_ = false;
    record_event(now, "input_live", input.source);
  }
  records_.record(storage::InputRecord{session_id_, input.sequence, now, input.client_time_ms, input_.command.speed_mps,
                                       input_.command.curvature_per_m, input.source});
  return InputVerdict::taken;
}

InputVerdict SessionCore::on_arm_target(nanoseconds now, const ArmTargetInput& input) {
  if (stopped_) return InputVerdict::session_ended;
  if (!catching_) return InputVerdict::wrong_room;
  catching_->on_arm_target(now, input);
  return InputVerdict::taken;
}

std::optional<std::uint32_t> SessionCore::request_throw(nanoseconds now) {
  if (stopped_ || !catching_) return std::nullopt;
  return catching_->request_throw(now);
}

void SessionCore::send_catching(nanoseconds now, bool commanding) {
  const CatchingOutgoing out = catching_->advance(now, virtual_delay_, sync_, commanding);
  if (out.arm_command) send(now, *out.arm_command);
  if (out.throw_request) send(now, *out.throw_request);
}

drive::Command SessionCore::current_command(nanoseconds now) const noexcept {
  // A console that stopped talking must not leave the robot driving.
  if (now - last_input_at_ > config_.input_timeout) return drive::Command{};
  return input_.command;
}

void SessionCore::send(nanoseconds now, const wire::Payload& payload) { (void)outbox_.push(session_id_, now, payload); }

void SessionCore::send_command(nanoseconds now) {
  const drive::Command command = stopped_ ? drive::Command{} : current_command(now);
  if (!stopped_ && !input_timed_out_ && now - last_input_at_ > config_.input_timeout) {
    input_timed_out_ = true;
    record_event(now, "input_timeout", "no operator input: commanding a stop");
  }
  // Executed τv from now, in the robot's clock.
  const nanoseconds exec_server = now + virtual_delay_;
  const nanoseconds exec_agent = sync_.to_agent(exec_server);
  const auto mode = command.mode == drive::Command::Mode::spin ? wire::CommandMode::spin : wire::CommandMode::arc;
  wire::DriveCommand d{exec_agent, command.speed_mps, command.curvature_per_m, ++command_sequence_,
                       static_cast<std::uint8_t>(recent_count_), mode, command.turn_rate_radps, recent_commands_};
  send(now, d);
  // Remembered for the next datagrams, which repeat it.
  std::copy_backward(recent_commands_.begin(), recent_commands_.end() - 1, recent_commands_.end());
  recent_commands_[0] = {command_sequence_, exec_agent, command.speed_mps, command.curvature_per_m, mode,
                         command.turn_rate_radps};
  recent_count_ = std::min(recent_count_ + 1, recent_commands_.size());
  haptics::PredictorEvent e;
  e.kind = haptics::PredictorEvent::Kind::command;
  e.time = exec_server;
  e.command = command;
  to_predictor(e);
  ++stats_.commands_sent;
  last_command_ = command;
  records_.record(storage::CommandRecord{session_id_, command_sequence_, now, exec_agent, command.speed_mps,
                                         command.curvature_per_m, mode == wire::CommandMode::spin,
                                         command.turn_rate_radps});
}

void SessionCore::advance(nanoseconds now) {
  if (stopped_) return;
  (void)haptics_.prediction.take(prediction_);
  take_handle_command(now);
  record_haptic_samples();
  slew_virtual_delay(now);
  if (now >= next_time_request_) {
    send(now, wire::TimeRequest{});
    ++stats_.time_requests_sent;
    const bool fast = sync_.round_trips().samples < fast_time_sync_exchanges;
    next_time_request_ = now + (fast ? fast_time_sync_period : period_of(config_.time_sync_rate_hz));
    adapt_virtual_delay();
  }
  // A wall clock stepped back must not leave requests and commands waiting for the old future.
  if (next_time_request_ > now + std::chrono::seconds(1)) next_time_request_ = now;
  if (next_command_ > now + std::chrono::seconds(1)) next_command_ = now;
  // No motion command before the clocks are known, nor (adaptive) before τv
  // is: its execution time would be a guess.
  const bool commanding = sync_.synced() && (!config_.adaptive_virtual_delay || virtual_delay_settled_);
  if (catching_) {
    send_catching(now, commanding);
  } else if (commanding) {
    while (next_command_ <= now) {
      send_command(now);
      next_command_ += period_of(config_.command_rate_hz);
      if (next_command_ + 4 * period_of(config_.command_rate_hz) < now) next_command_ = now + period_of(config_.command_rate_hz);
    }
  } else {
    next_command_ = now;
  }
  if (now >= next_prediction_log_) {
    const auto& p = prediction_;
    predictions_[predictions_next_] = {p.time, {p.corrected.x_m, p.corrected.y_m, p.corrected.heading_rad}};
    predictions_next_ = (predictions_next_ + 1) % prediction_log_limit;
    predictions_size_ = std::min(predictions_size_ + 1, prediction_log_limit);
    next_prediction_log_ += prediction_log_period;
    if (next_prediction_log_ < now) next_prediction_log_ = now + prediction_log_period;
  }
  const bool up = any_datagram_ && now - last_datagram_at_ <= config_.link_timeout;
  if (up != link_up_) {
    link_up_ = up;
    record_event(now, up ? "link_up" : "link_down",
                 up ? "" : "nothing from the agent for " + std::to_string(config_.link_timeout.count()) + " ms");
  }
}

void SessionCore::adapt_virtual_delay() {
  constexpr std::size_t enough_samples = 16;
  if (one_way_size_ < enough_samples) return;
  std::array<nanoseconds, one_way_window> sorted{};
  std::copy(one_way_.begin(), one_way_.begin() + static_cast<std::ptrdiff_t>(one_way_size_), sorted.begin());
  const auto end = sorted.begin() + static_cast<std::ptrdiff_t>(one_way_size_);
  // Nearest-rank 99th percentile: at most 1 % of commands take longer.
  const auto rank = static_cast<std::ptrdiff_t>(std::ceil(0.99 * static_cast<double>(one_way_size_))) - 1;
  std::nth_element(sorted.begin(), sorted.begin() + rank, end);
  one_way_p99_ = sorted[static_cast<std::size_t>(rank)];
  if (!config_.adaptive_virtual_delay) return;
  virtual_delay_target_ = std::clamp(one_way_p99_ + nanoseconds{config_.virtual_delay_margin},
                                     nanoseconds{config_.min_virtual_delay}, nanoseconds{config_.max_virtual_delay});
  // The first estimate is taken at once: no command has been sent yet.
  if (!virtual_delay_settled_) {
    set_virtual_delay(virtual_delay_target_);
    virtual_delay_settled_ = true;
  }
}

void SessionCore::slew_virtual_delay(nanoseconds now) {
  const nanoseconds elapsed = now - last_adapted_;
  last_adapted_ = now;
  if (!config_.adaptive_virtual_delay || !virtual_delay_settled_) return;
  // After that τv follows its target slowly, so what the operator sees never jumps.
  const nanoseconds current = virtual_delay_;
  const auto step = static_cast<nanoseconds::rep>(std::chrono::duration<double>(elapsed).count() *
                                                  config_.max_virtual_delay_rate * 1e9);
  if (current != virtual_delay_target_) {
    set_virtual_delay(current + nanoseconds{std::clamp((virtual_delay_target_ - current).count(), -step, step)});
  }
}

void SessionCore::stop(nanoseconds now) {
  if (stopped_) return;
  stopped_ = true;
  if (catching_) {
    send(now, catching_->home_command(now, virtual_delay_, sync_));  // the arm is not left reaching out
  } else {
    send_command(now);  // a stop, so the robot is not left on its last motion
  }
  record_event(now, "session_ended", "");
}

void SessionCore::on_datagram(nanoseconds now, std::span<const std::byte> bytes) {
  if (stopped_) return;
  wire::Datagram d;
  if (receiver_.open(bytes, d) != wire::ReceiveVerdict::ok) return;
  ++stats_.datagrams_received;
  // One sequence covers everything the agent sends: gaps are losses.
  const std::uint64_t seq = d.header.sequence;
  // The agent numbers from its clock in ns: a leap of more than a million
  // numbers is not loss but a restarted agent.
  constexpr std::uint64_t restart_leap = 1'000'000;
  if (any_datagram_ && seq > newest_in_sequence_ + restart_leap) {
    ++stats_.agent_restarts;
    record_event(now, "agent_restarted", "its datagram numbers leapt ahead: counting loss afresh");
    first_in_sequence_ = seq;
    newest_in_sequence_ = seq;
    received_since_first_ = 0;
    newest_odometry_sequence_ = 0;
    // Its odometry starts again from zero: measure the new frame afresh.
    haptics::PredictorEvent e;
    e.kind = haptics::PredictorEvent::Kind::reset_measurements;
    to_predictor(e);
  }
  ++received_since_first_;
  if (!any_datagram_) {
    first_in_sequence_ = seq;
    newest_in_sequence_ = seq;
  } else if (seq < newest_in_sequence_) {
    ++stats_.out_of_order;
  } else {
    newest_in_sequence_ = seq;
  }
  any_datagram_ = true;
  last_datagram_at_ = now;
  const std::uint64_t expected = newest_in_sequence_ - first_in_sequence_ + 1;
  stats_.lost_estimate = expected > received_since_first_ ? expected - received_since_first_ : 0;
  stats_.loss_rate = static_cast<double>(stats_.lost_estimate) / static_cast<double>(expected);
  stats_.reorder_rate = static_cast<double>(stats_.out_of_order) / static_cast<double>(stats_.datagrams_received);

  if (const auto* reply = std::get_if<wire::TimeReply>(&d.payload)) {
    records_.record(storage::TimeExchangeRecord{session_id_, reply->request_sent, reply->request_received,
                                                d.header.send_time, now});
    if (sync_.add(link::TimeExchange{reply->request_sent, reply->request_received, d.header.send_time, now}, now)) {
      // The request took the commands' way: its trip is a sample of their delay.
      one_way_[one_way_next_] = sync_.to_server(reply->request_received) - reply->request_sent;
      one_way_next_ = (one_way_next_ + 1) % one_way_window;
      one_way_size_ = std::min(one_way_size_ + 1, one_way_window);
    }
  } else if (const auto* odometry = std::get_if<wire::Odometry>(&d.payload)) {
    handle_odometry(now, d.header, *odometry);
  } else if (const auto* fix = std::get_if<wire::Localization>(&d.payload)) {
    ++stats_.localizations_received;
    records_.record(storage::PoseRecord{storage::PoseRecord::Kind::localization, session_id_, d.header.sequence,
                                        fix->measured_at, now, fix->x_m, fix->y_m, fix->heading_rad});
    if (sync_.synced()) {
      haptics::PredictorEvent e;
      e.kind = haptics::PredictorEvent::Kind::laser;
      e.time = sync_.to_server(fix->measured_at);
      e.state = drive::State{fix->x_m, fix->y_m, fix->heading_rad, 0.0, 0.0};
      to_predictor(e);
    }
  } else if (const auto* truth = std::get_if<wire::GroundTruth>(&d.payload)) {
    handle_ground_truth(now, *truth);
  } else if (const auto* ball = std::get_if<wire::BallEstimateMessage>(&d.payload)) {
    if (catching_) catching_->on_ball_estimate(now, *ball, sync_);
  } else if (const auto* arm = std::get_if<wire::ArmState>(&d.payload)) {
    if (catching_) catching_->on_arm_state(now, *arm, sync_);
  }
}

void SessionCore::handle_odometry(nanoseconds now, const wire::Header& h, const wire::Odometry& o) {
  records_.record(storage::OdometryRecord{session_id_, h.sequence, o.measured_at, now, o.x_m, o.y_m, o.heading_rad,
                                          o.speed_mps, o.turn_rate_radps, o.last_command_sequence});
  ++stats_.odometry_received;
  if (h.sequence <= newest_odometry_sequence_) return;  // a late one: recorded, not used
  newest_odometry_sequence_ = h.sequence;
  measured_ = o;
  if (!has_truth_) keep_pose(ReportedPose{o.measured_at, o.x_m, o.y_m, o.heading_rad, o.speed_mps, false, 0});
  stats_.watchdog_stop = (o.flags & wire::odometry_watchdog_stop) != 0;
  stats_.late_command_rate =
      o.commands_received > 0 ? static_cast<double>(o.commands_late) / static_cast<double>(o.commands_received) : 0.0;
  if (sync_.synced()) {
    haptics::PredictorEvent e;
    e.kind = haptics::PredictorEvent::Kind::odometry;
    e.time = sync_.to_server(o.measured_at);
    e.state = drive::State{o.x_m, o.y_m, o.heading_rad, o.speed_mps, o.turn_rate_radps};
    to_predictor(e);
  }
}

void SessionCore::keep_poses(bool on) {
  keep_poses_ = on;
  poses_.clear();
  if (on) poses_.reserve(pose_log_limit);
}

void SessionCore::keep_pose(const ReportedPose& p) {
  if (!keep_poses_) return;
  if (poses_.size() >= pose_log_limit) poses_.erase(poses_.begin());
  poses_.push_back(p);
}

std::vector<ReportedPose> SessionCore::take_poses() {
  std::vector<ReportedPose> taken;
  taken.swap(poses_);
  if (keep_poses_) poses_.reserve(pose_log_limit);
  return taken;
}

void SessionCore::handle_ground_truth(nanoseconds now, const wire::GroundTruth& g) {
  records_.record(storage::PoseRecord{storage::PoseRecord::Kind::ground_truth, session_id_, 0, g.measured_at, now,
                                      g.x_m, g.y_m, g.heading_rad, g.collisions});
  if (keep_poses_) {
    double speed = 0.0;
    if (has_truth_ && g.measured_at > truth_.measured_at) {
      speed = std::hypot(g.x_m - truth_.x_m, g.y_m - truth_.y_m) /
              std::chrono::duration<double>(g.measured_at - truth_.measured_at).count();
    }
    if (!has_truth_ || g.measured_at > truth_.measured_at) {
      keep_pose(ReportedPose{g.measured_at, g.x_m, g.y_m, g.heading_rad, speed, true, g.collisions});
    }
  }
  truth_ = g;
  has_truth_ = true;
  if (!sync_.synced() || predictions_size_ == 0) return;
  // What did we show for that instant? Interpolated between the logged predictions around it.
  const nanoseconds t = sync_.to_server(g.measured_at);
  const std::size_t oldest = (predictions_next_ + prediction_log_limit - predictions_size_) % prediction_log_limit;
  const LoggedPrediction* before = nullptr;
  const LoggedPrediction* after = nullptr;
  for (std::size_t i = 0; i < predictions_size_; ++i) {
    const auto& p = predictions_[(oldest + i) % prediction_log_limit];
    if (p.time <= t) before = &p;
    if (p.time >= t) {
      after = &p;
      break;
    }
  }
  if (before == nullptr || after == nullptr || after->time - before->time > 2 * prediction_log_period) return;
  const double f = after->time > before->time
                       ? std::chrono::duration<double>(t - before->time) / std::chrono::duration<double>(after->time - before->time)
                       : 0.0;
  const double x = before->pose.x_m + f * (after->pose.x_m - before->pose.x_m);
  const double y = before->pose.y_m + f * (after->pose.y_m - before->pose.y_m);
  const double e = std::hypot(x - g.x_m, y - g.y_m);
  error_sum_sq_ += e * e;
  ++error_samples_;
}

void SessionCore::record_event(nanoseconds now, const std::string& kind, const std::string& detail) {
  records_.record(storage::EventRecord{session_id_, now, kind, detail});
}

SessionSnapshot SessionCore::snapshot(nanoseconds now) const {
  SessionSnapshot s;
  s.now = now;
  s.link_up = link_up_;
  if (!link_up_) {
    s.link_down_reason = !any_datagram_ ? "nothing received from the agent yet"
                                        : "nothing from the agent for over " +
                                              std::to_string(config_.link_timeout.count()) + " ms";
  }
  s.last_datagram_at = last_datagram_at_;
  s.prediction = prediction_;
  s.measured = measured_;
  s.has_ground_truth = has_truth_;
  s.ground_truth = truth_;
  s.prediction_error_samples = error_samples_;
  s.prediction_rms_error_m = error_samples_ > 0 ? std::sqrt(error_sum_sq_ / static_cast<double>(error_samples_)) : 0.0;
  s.command = last_command_;
  s.input_live = !input_timed_out_;
  s.last_input_at = last_input_at_;
  s.input_source = input_.source;
  s.virtual_delay = virtual_delay_;
  s.adaptive_virtual_delay = config_.adaptive_virtual_delay;
  s.virtual_delay_target = config_.adaptive_virtual_delay ? virtual_delay_target_ : virtual_delay_;
  s.one_way_p99 = one_way_p99_;
  s.link = stats_;
  s.link.round_trip = sync_.round_trips();
  s.link.clock_synced = sync_.synced();
  s.link.clock_offset = sync_.offset();
  if (catching_) s.catching = catching_->snapshot(now, virtual_delay_);
  return s;
}

}  // namespace leadtime::server
