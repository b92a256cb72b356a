#pragma once

// How every Leadtime program starts and ends (leadtime-server, -agent,
// -bridge, -subject, -ball-vision): its flags through CLI11, with --help,
// --version and --log-level; log lines on stderr through spdlog, in one
// format for all of them:
//   2026-12-24 11:23:22.123 leadtime-server info: listening on …
// and one exit policy: 0 after --help or --version (or as the program
// says), 2 for a bad flag or a leadtime::Error (its message logged: it names
// the file, field or value at fault), 1 for anything unexpected.

#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <functional>
#include <optional>
#include <string>
#include <string_view>

namespace leadtime {

class Program {
 public:
  // `name` is the program's (leadtime-…), `description` the first lines of its --help.
  Program(std::string name, const std::string& description);

  [[nodiscard]] CLI::App& flags() noexcept { return app_; }
  [[nodiscard]] const std::string& name() const noexcept { return name_; }

  // Parses the flags, sets up logging at the chosen level, runs `body` and
  // returns the exit status to give main.
  [[nodiscard]] int run(int argc, char** argv, const std::function<int()>& body);

 private:
  std::string name_;
  CLI::App app_;
  std::string log_level_ = "info";
};

// The levels --log-level takes, for its --help.
inline constexpr std::string_view log_levels = "trace, debug, info, warn, error, off";
[[nodiscard]] std::optional<spdlog::level::level_enum> parse_log_level(std::string_view text) noexcept;

// The programs' one line format (spdlog's pattern syntax).
inline constexpr const char* log_pattern = "%Y-%m-%d %H:%M:%S.%e %n %^%l%$: %v";

// Logging as the programs have it, for a program's name, to stderr (a test
// may give a shorter pattern, e.g. "%n: %v", to compare whole lines).
void init_logging(const std::string& program, spdlog::level::level_enum level = spdlog::level::info,
                  const char* pattern = log_pattern);

}  // namespace leadtime
