#include "robot_agent/agent_core.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string_view>

namespace leadtime::agent {

using std::chrono::nanoseconds;

namespace {

void bump(std::atomic<std::uint64_t>& c) noexcept { c.fetch_add(1, std::memory_order_relaxed); }

std::uint32_t clamp32(std::uint64_t v) noexcept { return static_cast<std::uint32_t>(std::min<std::uint64_t>(v, UINT32_MAX)); }

}  // namespace

AgentCore::AgentCore(const AgentCoreOptions& options, const wire::LinkKey& key, nanoseconds start)
    : options_(options),
      receiver_(key),
      // Numbered from the clock, so a restarted agent's numbers still grow
      // past the server's replay window.
      outbox_(key, static_cast<std::uint64_t>(std::max(nanoseconds{0}, start).count())),
      schedule_(options.max_hold),
      robot_(options.robot),
      next_control_(start),
      next_odometry_(start),
      next_localization_(start),
      site_(options.catching ? std::make_unique<CatchingSite>(*options.catching, start) : nullptr),
      next_auto_throw_(start + options.auto_throw_period) {}

bool AgentCore::on_datagram(nanoseconds now, std::span<const std::byte> bytes) noexcept {
  wire::Datagram d;
  if (receiver_.open(bytes, d) != wire::ReceiveVerdict::ok) return false;
  if (!has_session_ || d.header.session_id != session_id_) {
    // The receiver has moved to a newer session: its commands number afresh.
    schedule_.reset();
    if (site_) {
      site_->restart_numbering();
      next_auto_throw_ = now + options_.auto_throw_period;  // the arm's commands flow first
    }
    has_session_ = true;
    session_id_ = d.header.session_id;
    bump(counters_.sessions_seen);
  }
  if (const auto* command = std::get_if<wire::DriveCommand>(&d.payload)) {
    if (site_) {
      bump(counters_.wrong_site_messages);
    } else {
      handle_command(now, d.header, *command);
    }
  } else if (const auto* arm = std::get_if<wire::ArmCommand>(&d.payload)) {
    handle_arm_command(*arm);
  } else if (const auto* request = std::get_if<wire::ThrowRequest>(&d.payload)) {
    bump(counters_.throw_requests);
    if (site_) {
      site_->request_throw(request->throw_number);
    } else {
      bump(counters_.wrong_site_messages);
    }
  } else if (std::holds_alternative<wire::TimeRequest>(d.payload)) {
    bump(counters_.time_requests);
    // t2 and t3 are both `now`: the reply leaves at once.
    send(now, wire::TimeReply{d.header.send_time, now});
  }
  return true;
}

void AgentCore::handle_command(nanoseconds now, const wire::Header&, const wire::DriveCommand& c) noexcept {
  bump(counters_.commands_received);
  // The datagram's own command, then the earlier ones it repeats: those fill
  // in for datagrams lost on the way, and are silent when already known.
  const auto admit = [&](const TimedCommand& timed, bool repeated) {
    const Admission a = schedule_.admit(timed, now);
    switch (a) {
      case Admission::held:
      case Admission::late:
        if (a == Admission::late && !repeated) bump(counters_.commands_late);
        if (repeated) bump(counters_.commands_recovered);
        newest_exec_time_ = std::max(newest_exec_time_, std::max(timed.exec_time, now));
        any_command_ = true;
        break;
      case Admission::duplicate: break;
      case Admission::stale:
        if (!repeated) bump(counters_.commands_stale);
        break;
      case Admission::too_far_ahead: bump(counters_.commands_too_far_ahead); break;
      case Admission::queue_full: bump(counters_.commands_queue_full); break;
    }
  };
  const auto motion = [](wire::CommandMode mode, double speed, double curvature, double turn_rate) {
    drive::Command m{speed, curvature};
    if (mode == wire::CommandMode::spin) {
      m.mode = drive::Command::Mode::spin;
      m.turn_rate_radps = turn_rate;
    }
    return m;
  };
  admit(TimedCommand{c.sequence, c.exec_time, motion(c.mode, c.speed_mps, c.curvature_per_m, c.turn_rate_radps)},
        false);
  for (std::size_t i = 0; i < std::min<std::size_t>(c.earlier_count, wire::DriveCommand::repeated); ++i) {
    const auto& e = c.earlier[i];
    admit(TimedCommand{e.sequence, e.exec_time, motion(e.mode, e.speed_mps, e.curvature_per_m, e.turn_rate_radps)},
          true);
  }
}

void AgentCore::control_step(nanoseconds t) noexcept {
  if (const auto due = schedule_.take_due(t)) {
    active_ = due->command;
    active_sequence_ = due->sequence;
    bump(counters_.commands_executed);
    watchdog_stopped_ = false;
  }
  if (any_command_ && !watchdog_stopped_ && t > newest_exec_time_ + options_.watchdog_grace) {
    // Brake along the present arc at the braking deceleration.
    active_.speed_mps = 0.0;
    watchdog_stopped_ = true;
    bump(counters_.watchdog_stops);
  }
  robot_.step(active_, options_.control_period);
  if (robot_.collisions() != collisions_logged_) {
    collisions_logged_ = robot_.collisions();
    if (options_.log_collisions) log_collision();
  }
}

void AgentCore::log_collision() const noexcept {
  const PoseSample& at = robot_.last_contact();
  const std::string_view what = options_.robot.world
                                    ? world::nearest_thing(*options_.robot.world, at.x_m, at.y_m)
                                    : std::string_view("?");
  // Once per bump, from the control loop's thread: rare enough to write at once.
  std::fprintf(stderr, "leadtime-agent: collision %u with '%.*s' at x %.3f m, y %.3f m, heading %.1f deg\n",
               static_cast<unsigned>(robot_.collisions()), static_cast<int>(what.size()), what.data(), at.x_m, at.y_m,
               at.heading_rad * 180.0 / std::numbers::pi);
}

void AgentCore::handle_arm_command(const wire::ArmCommand& c) noexcept {
  bump(counters_.arm_commands_received);
  if (!site_) {
    bump(counters_.wrong_site_messages);
    return;
  }
  const models::ArmControl control = c.mode == wire::ArmMode::operator_target ? models::ArmControl::target
                                     : c.mode == wire::ArmMode::automatic     ? models::ArmControl::automatic
                                                                              : models::ArmControl::home;
  site_->schedule_command(c.exec_time, c.sequence, control, Eigen::Vector3d(c.target_m[0], c.target_m[1], c.target_m[2]));
}

void AgentCore::SiteReporter::on_frame(const SiteFrame& f) {
  if (!core_.has_session_) return;
  wire::BallEstimateMessage b;
  b.estimate_time = f.estimate.valid && f.ball_in_flight ? f.estimate.time : f.time;
  b.throw_number = f.throw_number;
  b.flags = wire::ball_simulated;
  if (f.estimate.valid && f.ball_in_flight) {
    b.flags |= wire::ball_valid | wire::ball_in_flight;
    for (int i = 0; i < 3; ++i) {
      b.position_m[i] = f.estimate.state.position_m[i];
      b.velocity_mps[i] = f.estimate.state.velocity_mps[i];
    }
    std::size_t k = 0;
    for (int r = 0; r < 6; ++r) {
      for (int c = r; c < 6; ++c) b.covariance[k++] = f.estimate.covariance(r, c);
    }
  }
  core_.send(f.time, b);

  wire::ArmState a;
  a.measured_at = f.time;
  for (int i = 0; i < 6; ++i) {
    a.q_rad[i] = f.arm.q_rad[i];
    a.qd_radps[i] = f.arm.qd_radps[i];
  }
  a.last_command_sequence = f.last_command_sequence;
  a.flags = wire::arm_simulated | (f.assisted ? wire::arm_assisted : 0U);
  a.throws_fired = f.throws_fired;
  if (f.last_throw) {
    a.last_throw_number = f.last_throw->number;
    a.last_verdict = f.last_throw->outcome == ThrowOutcome::caught ? wire::ThrowVerdict::caught : wire::ThrowVerdict::missed;
    a.last_closest_m = std::isfinite(f.last_throw->closest_m) ? f.last_throw->closest_m : 1e9;
  }
  core_.send(f.time, a);
}

void AgentCore::SiteReporter::on_throw_end(const ThrowRecord& r) {
  if (!core_.options_.log_collisions) return;
  // Once per throw: rare enough to write at once.
  std::fprintf(stderr, "leadtime-agent: throw %u %s, closest %.3f m from the can's opening\n",
               static_cast<unsigned>(r.number), r.outcome == ThrowOutcome::caught ? "caught" : "missed", r.closest_m);
}

void AgentCore::advance_catching(nanoseconds now) {
  // As for the robot below: a stepped clock restarts the schedule from now.
  const nanoseconds lag = now - site_->next_step();
  if (lag < -std::chrono::seconds(1) || lag > std::chrono::seconds(1)) site_->skip_to(now);
  if (has_session_ && options_.auto_throw_period > nanoseconds{0} && now >= next_auto_throw_ && !site_->ball_flying()) {
    site_->request_throw(site_->throws_fired() + 1);
    next_auto_throw_ = now + options_.auto_throw_period;
  }
  site_->advance(now, reporter_);
}

void AgentCore::advance(nanoseconds now) noexcept {
  if (site_) {
    try {
      advance_catching(now);
    } catch (const std::exception& e) {
      // Rendering allocates: out of memory is the one thing that can throw.
      std::fprintf(stderr, "leadtime-agent: catching site step failed: %s\n", e.what());
    }
    return;
  }
  // The wall clock can be stepped: backwards, the schedule would wait for the
  // old future; far forwards, it would run a burst of steps for time that
  // never passed. Either way the schedule restarts from now. (A stall of the
  // process shorter than that is caught up step by step.)
  const nanoseconds lag = now - next_control_;
  if (lag < -std::chrono::seconds(1) || lag > std::chrono::seconds(1)) {
    next_control_ = next_odometry_ = next_localization_ = now;
  }
  while (next_control_ <= now) {
    // The robot's state now is its state at t: report it, then step past t.
    const nanoseconds t = next_control_;
    if (t >= next_odometry_) {
      next_odometry_ += options_.odometry_period;
      if (has_session_) {
        const drive::State& o = robot_.odometry();
        wire::Odometry m{t, o.x_m, o.y_m, o.heading_rad, o.speed_mps, o.turn_rate_radps, active_sequence_,
                         clamp32(counters_.commands_late.load(std::memory_order_relaxed)),
                         clamp32(counters_.commands_stale.load(std::memory_order_relaxed)),
                         (watchdog_stopped_ ? wire::odometry_watchdog_stop : 0U) | wire::odometry_simulated,
                         clamp32(counters_.commands_received.load(std::memory_order_relaxed))};
        send(t, m);
        if (options_.report_ground_truth) {
          const drive::State& g = robot_.truth();
          send(t, wire::GroundTruth{t, g.x_m, g.y_m, g.heading_rad, robot_.collisions()});
        }
      }
    }
    if (t >= next_localization_) {
      next_localization_ += options_.localization_period;
      if (fixes_size_ < pending_fix_limit) fixes_[fixes_size_++] = {t, t + options_.localization_processing, robot_.localize()};
    }
    control_step(t);
    next_control_ += options_.control_period;
    // Localizations finish their processing in the order they started.
    std::size_t done = 0;
    while (done < fixes_size_ && fixes_[done].ready_at <= t) {
      if (has_session_) {
        const auto& f = fixes_[done];
        send(t, wire::Localization{{f.measured_at, f.pose.x_m, f.pose.y_m, f.pose.heading_rad}});
      }
      ++done;
    }
    if (done > 0) {
      std::copy(fixes_.begin() + static_cast<std::ptrdiff_t>(done),
                fixes_.begin() + static_cast<std::ptrdiff_t>(fixes_size_), fixes_.begin());
      fixes_size_ -= done;
    }
  }
}

void AgentCore::send(nanoseconds now, const wire::Payload& payload) noexcept {
  if (outbox_.push(session_id_, now, payload)) bump(counters_.sent);
}

}  // namespace leadtime::agent
