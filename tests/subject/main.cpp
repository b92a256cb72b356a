// leadtime-subject: a SIMULATED operator for the catching room. Joins a
// session's console WebSocket with its join token, watches the ball and its
// trajectory as a console shows them, and moves the can as a synthetic
// catcher of the chosen skill would (tests/subject/subject_model.hpp),
// sending arm_target frames with source "synthetic". For rehearsing and
// regression-testing a study without people; its data say it was synthetic.

#include <signal.h>

#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>
#include <string>
#include <thread>

#include "tests/subject/join_url.hpp"
#include "tests/subject/subject_client.hpp"
#include "shared/core/endpoint.hpp"
#include "shared/core/error.hpp"
#include "shared/core/program.hpp"
#include "shared/core/random_token.hpp"
#include "shared/core/version.hpp"

namespace {

using leadtime::Error;
namespace subject = leadtime::subject;
namespace intent = leadtime::intent;

struct Flags {
  std::string server = "127.0.0.1:8080";
  std::uint64_t session = 0;
  std::string join_token;
  std::string join_url;
  std::string skill = "intermediate";
  std::uint64_t seed = 1;
  double rate_hz = 100.0;
  std::uint32_t throws = 0;
  std::string log;
};

const std::map<std::string, intent::Skill> skills = {
    {"novice", intent::Skill::novice}, {"intermediate", intent::Skill::intermediate}, {"expert", intent::Skill::expert}};

// Stops the client on SIGINT or SIGTERM, from a thread of its own.
class SignalStop {
 public:
  explicit SignalStop(subject::SubjectClient& client) {
    sigemptyset(&signals_);
    sigaddset(&signals_, SIGINT);
    sigaddset(&signals_, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &signals_, nullptr);
    waiter_ = std::thread([this, &client] {
      int s = 0;
      while (!done_) {
        const timespec poll{0, 100'000'000};
        s = sigtimedwait(&signals_, nullptr, &poll);
        if (s == SIGINT || s == SIGTERM) {
          client.stop();
          return;
        }
      }
    });
  }
  ~SignalStop() {
    done_ = true;
    waiter_.join();
  }
  SignalStop(const SignalStop&) = delete;
  SignalStop& operator=(const SignalStop&) = delete;

 private:
  sigset_t signals_{};
  std::atomic<bool> done_{false};
  std::thread waiter_;
};

int run_subject(const Flags& f) {
  subject::ClientConfig config;
  if (!f.join_url.empty()) {
    const subject::JoinLink link = subject::parse_join_url(f.join_url);
    config.server = link.server;
    config.session_id = link.session_id;
    config.join_token = link.join_token;
  } else {
    if (f.session == 0) throw Error("give the operator console link (--join-url URL) or --session N with --join-token");
    config.server = leadtime::parse_endpoint(f.server, "--server");
    config.session_id = f.session;
    config.join_token = f.join_token;
  }
  config.skill = skills.at(f.skill);
  config.seed = f.seed;
  config.rate_hz = f.rate_hz;
  config.throws = f.throws;
  std::FILE* log = nullptr;
  if (!f.log.empty()) {
    log = std::fopen(f.log.c_str(), "w");
    if (log == nullptr) throw Error("--log " + f.log + ": cannot be written");
    config.log = log;
  }
  subject::SubjectClient client(config);
  spdlog::info(
      "version {}: a SIMULATED operator (synthetic subject, skill {}, seed {}), not a person: arm targets at {:g} Hz "
      "with source \"synthetic\" to ws://{}{}{}",
      leadtime::version_string, f.skill, f.seed, f.rate_hz, config.server.to_string(), client.target(),
      f.throws > 0 ? ", for " + std::to_string(f.throws) + " throws" : std::string(", until the session ends"));
  subject::ClientSummary summary;
  {
    SignalStop signals(client);
    summary = client.run();
  }
  if (log != nullptr) std::fclose(log);
  const nlohmann::ordered_json line{{"type", "final"},
                                    {"ended", summary.ended},
                                    {"frames", summary.frames},
                                    {"bad_frames", summary.bad_frames},
                                    {"server_errors", summary.server_errors},
                                    {"targets_sent", summary.targets_sent},
                                    {"targets_dropped", summary.targets_dropped},
                                    {"throws_finished", summary.throws_finished},
                                    {"throws_reached_for", summary.throws_caught_for}};
  std::cout << line.dump() << std::endl;
  if (summary.failed) {
    spdlog::error("{}", summary.ended);
    return 1;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  leadtime::Program program(
      "leadtime-subject",
      "leadtime-subject: a SIMULATED operator for a catching session (a synthetic subject, not a person).\n"
      "Joins ws://SERVER/ws/sessions/ID as the operator (says \"ready\" when a study waits for it), watches the ball\n"
      "and its trajectory as the console shows\n"
      "them, and after each throw's go reaches for the catch point as a human catcher of the chosen skill would\n"
      "(reaction time, a minimum-jerk reach with perception error, corrections, tremor, sensor noise), then brings\n"
      "the can home. Sends arm_target frames with source \"synthetic\", so the recorded data say so. Prints one JSON\n"
      "line when it ends; exit 0 when the session ended or the throws were done, 1 on a network failure, 2 on a\n"
      "bad flag or set-up.");
  CLI::App& app = program.flags();
  app.footer(
      "Examples:\n"
      "  leadtime-subject --join-url 'http://127.0.0.1:8080/?session=3&token=TOKEN' --skill expert --seed 7\n"
      "  leadtime-subject --session 3 --join-token TOKEN --skill expert --seed 7\n"
      "  LEADTIME_JOIN_TOKEN=TOKEN leadtime-subject --session 3 --throws 10 --log targets.jsonl");
  Flags f;
  CLI::Option* url = app.add_option("--join-url", f.join_url,
                                     "the operator console link the experimenter pages show for a study session "
                                     "(http://HOST:PORT/?session=N&token=JOIN): the server, session and join token "
                                     "in one");
  app.add_option("--server", f.server, "the session server's HOST:PORT (numeric address)")
      ->capture_default_str()
      ->excludes(url);
  app.add_option("--session", f.session, "the session to operate (its number in the API); or --join-url")
      ->check(CLI::PositiveNumber)
      ->excludes(url);
  app.add_option("--join-token", f.join_token, "the session's join token (POST /api/sessions gives it)")
      ->envname("LEADTIME_JOIN_TOKEN")
      ->check([](const std::string& t) { return leadtime::join_token_problem(t); })
      ->excludes(url);
  app.add_option("--skill", f.skill, "novice, intermediate or expert")
      ->check(CLI::IsMember({"novice", "intermediate", "expert"}))
      ->capture_default_str();
  app.add_option("--seed", f.seed, "the subject's seed: the same seed, the same subject")->capture_default_str();
  app.add_option("--rate-hz", f.rate_hz,
                 "arm targets per second, sent all the time as a held device reports the hand (1 to 1000)")
      ->check(CLI::Range(1.0, 1000.0))
      ->capture_default_str();
  app.add_option("--throws", f.throws, "stop after this many finished throws (0: until the session ends)")
      ->check(CLI::Range(0, 100000))
      ->capture_default_str();
  app.add_option("--log", f.log, "write every target sent to this file, one JSON line each");
  return program.run(argc, argv, [&] { return run_subject(f); });
}
