#include "shared/core/program.hpp"

#include <spdlog/sinks/stdout_color_sinks.h>

#include <array>
#include <exception>
#include <utility>

#include "shared/core/error.hpp"
#include "shared/core/version.hpp"

namespace leadtime {

std::optional<spdlog::level::level_enum> parse_log_level(std::string_view text) noexcept {
  using spdlog::level::level_enum;
  constexpr std::array<std::pair<std::string_view, level_enum>, 6> levels{{{"trace", level_enum::trace},
                                                                           {"debug", level_enum::debug},
                                                                           {"info", level_enum::info},
                                                                           {"warn", level_enum::warn},
                                                                           {"error", level_enum::err},
                                                                           {"off", level_enum::off}}};
  for (const auto& [name, level] : levels) {
    if (name == text) return level;
  }
  return std::nullopt;
}

void init_logging(const std::string& program, spdlog::level::level_enum level, const char* pattern) {
  auto logger = spdlog::get(program);
  if (!logger) logger = spdlog::stderr_color_mt(program);
  logger->set_pattern(pattern);
  logger->set_level(level);
  // Every line is written at once: a crash must not take the last ones with it.
  logger->flush_on(spdlog::level::trace);
  spdlog::set_default_logger(logger);
}

Program::Program(std::string name, const std::string& description) : name_(std::move(name)), app_(description) {
  app_.set_version_flag("--version", name_ + " " + version_string);
  app_.add_option("--log-level", log_level_, "what to log on stderr: " + std::string(log_levels))
      ->check([](const std::string& v) {
        return parse_log_level(v) ? std::string() : "must be one of " + std::string(log_levels);
      })
      ->capture_default_str();
}

int Program::run(int argc, char** argv, const std::function<int()>& body) {
  try {
    app_.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version exit 0; every usage error exits 2, like a bad config.
    return app_.exit(e) == 0 ? 0 : 2;
  }
  init_logging(name_, parse_log_level(log_level_).value_or(spdlog::level::info));
  try {
    return body();
  } catch (const Error& e) {
    spdlog::error("{}", e.what());
    return 2;
  } catch (const std::exception& e) {
    spdlog::critical("unexpected error: {}", e.what());
    return 1;
  }
}

}  // namespace leadtime
