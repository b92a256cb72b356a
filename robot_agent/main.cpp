// leadtime-agent: the robot-side program. This release drives a simulated
// differential-drive robot; it says so at start.

#include <CLI/CLI.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/signal_set.hpp>
#include <cstdio>
#include <iostream>

#include "robot_agent/agent.hpp"
#include "shared/core/error.hpp"
#include "shared/core/version.hpp"

namespace {

void print_counters(const leadtime::agent::Counters& c) {
  std::fprintf(stderr,
               "leadtime-agent: commands received %llu, executed %llu, late %llu, stale %llu, "
               "too far ahead %llu; odometry sent %llu; watchdog stops %llu; sessions %llu; datagrams dropped %llu\n",
               static_cast<unsigned long long>(c.commands_received.load()),
               static_cast<unsigned long long>(c.commands_executed.load()),
               static_cast<unsigned long long>(c.commands_late.load()),
               static_cast<unsigned long long>(c.commands_stale.load()),
               static_cast<unsigned long long>(c.commands_too_far_ahead.load()),
               static_cast<unsigned long long>(c.odometry_sent.load()),
               static_cast<unsigned long long>(c.watchdog_stops.load()),
               static_cast<unsigned long long>(c.sessions_seen.load()),
               static_cast<unsigned long long>(c.dropped.total()));
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "leadtime-agent: the robot side of a Leadtime link. Runs a SIMULATED differential-drive robot,\n"
      "executes the time-stamped speed/curvature commands a leadtime-server sends it over UDP,\n"
      "and reports odometry back to the sender of the newest command."};
  app.set_version_flag("--version", std::string("leadtime-agent ") + leadtime::version_string);

  std::string listen = "127.0.0.1:7100";
  leadtime::agent::Options options;
  double watchdog_ms = 500.0;
  app.add_option("--listen", listen, "UDP address to listen on, HOST:PORT (port 0: any free port)")
      ->capture_default_str();
  app.add_option("--odometry-rate-hz", options.odometry_rate_hz, "odometry datagrams per second")
      ->check(CLI::Range(1.0, 1000.0))
      ->capture_default_str();
  app.add_option("--watchdog-ms", watchdog_ms, "stop the robot when no command arrived for this long")
      ->check(CLI::Range(20.0, 60000.0))
      ->capture_default_str();
  app.add_option("--max-speed", options.robot.max_speed_mps, "robot speed limit [m/s]")
      ->check(CLI::Range(0.05, 10.0))
      ->capture_default_str();
  app.add_option("--max-accel", options.robot.max_accel_mps2, "robot acceleration limit [m/s^2]")
      ->check(CLI::Range(0.05, 20.0))
      ->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version exit 0; every usage error exits 2, like a bad config.
    return app.exit(e) == 0 ? 0 : 2;
  }

  try {
    options.listen = leadtime::parse_endpoint(listen, "--listen", /*allow_port_zero=*/true);
    options.watchdog = std::chrono::milliseconds(static_cast<long long>(watchdog_ms));

    boost::asio::io_context ioc(1);
    leadtime::SystemClock clock;
    leadtime::agent::Agent agent(ioc, options, clock);
    agent.start();

    boost::asio::signal_set signals(ioc, SIGINT, SIGTERM);
    signals.async_wait([&](const boost::system::error_code&, int) { ioc.stop(); });

    const auto local = agent.local_endpoint();
    std::cout << "leadtime-agent listening on udp " << local.address().to_string() << ":" << local.port()
              << " (simulated robot)" << std::endl;
    ioc.run();
    print_counters(agent.counters());
    return 0;
  } catch (const leadtime::Error& e) {
    std::cerr << "leadtime-agent: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "leadtime-agent: unexpected error: " << e.what() << "\n";
    return 1;
  }
}
