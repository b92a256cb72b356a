#pragma once

// Everything the robot agent does, without sockets or timers: the caller hands
// it datagrams and the time, and sends what it puts in its outbox. The same
// core runs behind UDP in leadtime-agent and on a virtual clock in tests.

#include <array>
#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>

#include "robot_agent/catching/catching_site.hpp"
#include "robot_agent/command_schedule.hpp"
#include "robot_agent/sim_robot.hpp"
#include "shared/protocol/link_key.hpp"
#include "shared/protocol/outbox.hpp"
#include "shared/protocol/secure_link.hpp"
#include "shared/protocol/wire.hpp"

namespace leadtime::agent {

struct AgentCoreOptions {
  SimRobotParams robot;
  std::chrono::nanoseconds control_period{std::chrono::milliseconds(5)};
  std::chrono::nanoseconds odometry_period{std::chrono::milliseconds(50)};
  std::chrono::nanoseconds localization_period{std::chrono::milliseconds(200)};
  std::chrono::nanoseconds localization_processing{std::chrono::milliseconds(150)};
  // Commands arrive ahead of their execution time; once the newest one's time
  // is this far in the past, the stream has stopped and the robot brakes.
  std::chrono::nanoseconds watchdog_grace{std::chrono::milliseconds(150)};
  std::chrono::nanoseconds max_hold{std::chrono::seconds(2)};
  bool report_ground_truth = true;  // the robot is simulated: say where it truly is
  bool log_collisions = true;       // one line on stderr when the robot runs into something
  // A catching room: the agent runs this SIMULATED catching site (arm,
  // launcher, cameras) instead of the driving robot.
  std::optional<CatchingSiteParams> catching;
  // Catching: fire a throw this often on its own while a server is linked
  // (0: only when the server asks).
  std::chrono::nanoseconds auto_throw_period{0};
};

struct AgentCounters {
  std::atomic<std::uint64_t> commands_received{0};
  std::atomic<std::uint64_t> commands_executed{0};
  std::atomic<std::uint64_t> commands_late{0};
  std::atomic<std::uint64_t> commands_recovered{0};  // a lost one, taken from a later datagram's repeat
  std::atomic<std::uint64_t> commands_stale{0};
  std::atomic<std::uint64_t> commands_too_far_ahead{0};
  std::atomic<std::uint64_t> commands_queue_full{0};
  std::atomic<std::uint64_t> time_requests{0};
  std::atomic<std::uint64_t> sent{0};
  std::atomic<std::uint64_t> watchdog_stops{0};
  std::atomic<std::uint64_t> sessions_seen{0};
  std::atomic<std::uint64_t> arm_commands_received{0};
  std::atomic<std::uint64_t> throw_requests{0};
  std::atomic<std::uint64_t> wrong_site_messages{0};  // a drive command at a catching site, or the reverse
};

class AgentCore {
 public:
  static constexpr std::size_t pending_fix_limit = 16;  // localizations being "processed"

  AgentCore(const AgentCoreOptions& options, const wire::LinkKey& key, std::chrono::nanoseconds start);

  // A datagram from the network at agent time `now`. True when it was
  // authentic and taken: replies go to its sender from then on.
  bool on_datagram(std::chrono::nanoseconds now, std::span<const std::byte> bytes) noexcept;
  // Runs the robot and the reports up to `now`.
  void advance(std::chrono::nanoseconds now) noexcept;

  // Hands every queued outgoing datagram to f(span<const std::byte>), then empties the outbox.
  template <typename F>
  void drain(F&& f) {
    outbox_.drain(std::forward<F>(f));
  }

  [[nodiscard]] const SimRobot& robot() const noexcept { return robot_; }
  // The catching site, in a catching room; null otherwise.
  [[nodiscard]] const CatchingSite* catching() const noexcept { return site_.get(); }
  [[nodiscard]] bool watchdog_stopped() const noexcept { return watchdog_stopped_; }
  [[nodiscard]] const AgentCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] const wire::ReceiveCounters& receive_counters() const noexcept { return receiver_.counters(); }

 private:
  struct PendingFix {
    std::chrono::nanoseconds measured_at{0};
    std::chrono::nanoseconds ready_at{0};
    PoseSample pose;
  };

  void handle_command(std::chrono::nanoseconds now, const wire::Header& h, const wire::DriveCommand& c) noexcept;
  void control_step(std::chrono::nanoseconds t) noexcept;
  void send(std::chrono::nanoseconds now, const wire::Payload& payload) noexcept;
  void log_collision() const noexcept;
  void handle_arm_command(const wire::ArmCommand& c) noexcept;
  void advance_catching(std::chrono::nanoseconds now);

  // Sends each camera frame's ball estimate and arm state.
  class SiteReporter final : public CatchingSiteObserver {
   public:
    explicit SiteReporter(AgentCore& core) noexcept : core_(core) {}
    void on_frame(const SiteFrame& frame) override;
    void on_throw_end(const ThrowRecord& record) override;

   private:
    AgentCore& core_;
  };

  AgentCoreOptions options_;
  wire::SecureReceiver receiver_;
  wire::Outbox outbox_;
  CommandSchedule schedule_;
  SimRobot robot_;

  bool has_session_ = false;
  std::uint32_t session_id_ = 0;
  drive::Command active_;
  std::uint64_t active_sequence_ = 0;
  bool any_command_ = false;
  std::chrono::nanoseconds newest_exec_time_{0};
  bool watchdog_stopped_ = false;
  std::uint32_t collisions_logged_ = 0;

  std::chrono::nanoseconds next_control_;
  std::chrono::nanoseconds next_odometry_;
  std::chrono::nanoseconds next_localization_;
  std::array<PendingFix, pending_fix_limit> fixes_{};
  std::size_t fixes_size_ = 0;

  std::unique_ptr<CatchingSite> site_;
  SiteReporter reporter_{*this};
  std::chrono::nanoseconds next_auto_throw_{0};

  AgentCounters counters_;
};

}  // namespace leadtime::agent
