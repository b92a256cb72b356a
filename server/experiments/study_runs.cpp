#include "server/experiments/study_runs.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <tuple>

#include "server/session/session.hpp"
#include "server/session/session_registry.hpp"
#include "server/storage/recorder.hpp"
#include "server/world/site_world.hpp"

namespace leadtime::server::experiments {

using nlohmann::json;
using Kind = StudyError::Kind;

namespace {

json presence_json(const OperatorPresence& p) {
  return json{{"connected", p.connected}, {"ready", p.ready}};
}

json view_json(const RunnerView& v, const json& subject, bool driving, const OperatorPresence& presence) {
  json j{{"state", v.state}, {"operator", presence_json(presence)}};
  if (v.of > 0) {
    j["number"] = v.number;
    j["of"] = v.of;
  }
  if (!v.message.empty()) {
    j["message"] = v.message;
  } else if (driving && v.state == "home_required") {
    j["message"] = "drive to the start and stop there";
  }
  if (!subject.is_null()) j["subject"] = subject;
  return j;
}

// The subject as the console needs it: the code, and the stereo settings the
// subject has (those left unset are left out: the console keeps its own).
json subject_view(const Subject& subject) {
  const StereoSettings& s = subject.answers.stereo;
  json stereo = json::object();
  if (s.eye_separation_mm) stereo["eye_separation_mm"] = *s.eye_separation_mm;
  if (s.zero_parallax_m) stereo["zero_parallax_m"] = *s.zero_parallax_m;
  if (s.screen_width_m) stereo["screen_width_m"] = *s.screen_width_m;
  if (s.mode) stereo["mode"] = name_of(*s.mode);
  return json{{"code", subject.code}, {"stereo", stereo}};
}

// The same file, or (when the protocol's path does not resolve from here) the same file name.
bool same_map(const std::string& protocol_map, const std::string& server_map) {
  std::error_code ec;
  const bool same = std::filesystem::equivalent(protocol_map, server_map, ec);
  if (!ec) return same;
  return std::filesystem::path(protocol_map).filename() == std::filesystem::path(server_map).filename();
}

// The course a driving protocol runs in `session`'s room, or why it cannot.
std::unique_ptr<CourseMonitor> course_for(const Protocol& protocol, const Session& session) {
  const std::string which = "session " + std::to_string(session.info().id);
  if (session.catching()) throw StudyError(Kind::conflict, which + " is in a catching room: a driving protocol needs a driving room");
  const SiteWorld* world = session.world();
  if (world == nullptr) {
    throw StudyError(Kind::conflict, which + " has no map: start the server with --map " + protocol.course_map);
  }
  if (!same_map(protocol.course_map, world->map().source)) {
    throw StudyError(Kind::conflict, "the protocol's course map is " + protocol.course_map + " but the server runs " +
                                         world->map().source + ": start the server with --map " + protocol.course_map);
  }
  if (!world->map().course) {
    throw StudyError(Kind::conflict, "map " + world->map().source +
                                         " has no course (a 'course' line with its start and finish, docs/world-maps.md)");
  }
  CourseParams params;
  params.time_limit = std::chrono::duration_cast<std::chrono::nanoseconds>(
      std::chrono::duration<double>(protocol.course_time_limit_s));
  return std::make_unique<CourseMonitor>(*world->map().course, world->collision(), params);
}

CoursePose course_pose(const ReportedPose& p) {
  return CoursePose{p.measured_at, p.x_m, p.y_m, p.heading_rad, p.speed_mps, p.ground_truth, p.collisions};
}

// A session given to a study must run at its protocol's τv: τv is fixed for a
// session's life (its predictor and every command's time are set by it).
void require_protocol_tau_v(const Session& session, const Protocol& protocol) {
  const auto wanted_ms = std::llround(protocol.virtual_delay_ms);
  const ServerConfig& runs_with = session.config();
  if (!runs_with.adaptive_virtual_delay && runs_with.virtual_delay.count() == wanted_ms) return;
  const std::string has = runs_with.adaptive_virtual_delay
                              ? std::string("an adaptive τv")
                              : "τv " + std::to_string(runs_with.virtual_delay.count()) + " ms";
  throw StudyError(Kind::conflict, "session " + std::to_string(session.info().id) + " runs at " + has +
                                       " but protocol '" + protocol.name + "' asks for " + std::to_string(wanted_ms) +
                                       " ms: start without session_id and the server makes the session with the "
                                       "protocol's τv and link");
}

}  // namespace

StudyRuns::StudyRuns(boost::asio::io_context& ioc, StudyRepository& studies, ScheduleRepository& schedule,
                     SessionRegistry& sessions, storage::Recorder& recorder, const Clock& clock, Endpoint agent,
                     RunnerParams params)
    : studies_(studies),
      schedule_(schedule),
      sessions_(sessions),
      recorder_(recorder),
      clock_(clock),
      agent_(std::move(agent)),
      params_(params),
      timer_(ioc, tick_rate_hz) {
  timer_.start([this] { tick(); });
}

StudyRuns::Run* StudyRuns::find(std::int64_t id) noexcept {
  const auto it = std::find_if(runs_.begin(), runs_.end(), [id](const Run& r) { return r.study_session_id == id; });
  return it == runs_.end() ? nullptr : &*it;
}

std::shared_ptr<Session> StudyRuns::session_for(std::int64_t id, std::optional<std::int64_t> session_id,
                                                const Protocol& protocol) {
  if (session_id) {
    auto session = sessions_.find_active(*session_id);
    if (!session) throw StudyError(Kind::conflict, "session " + std::to_string(*session_id) + " is not active");
    return session;
  }
  SessionRegistry::Settings settings;
  settings.virtual_delay = std::chrono::milliseconds(std::llround(protocol.virtual_delay_ms));
  if (!protocol.link_emulation.empty()) settings.link_emulation = link::LinkProfile::parse(protocol.link_emulation);
  auto made = sessions_.create("study session " + std::to_string(id), agent_, settings);
  if (!made.conflict.empty()) throw StudyError(Kind::conflict, made.conflict);
  if (!made.session) throw StudyError(Kind::conflict, "the live session could not be made: " + made.failure);
  made_sessions_.push_back(made.session->info().id);
  return made.session;
}

void StudyRuns::launch(std::int64_t id, std::optional<std::int64_t> session_id, bool resuming) {
  // What its stopped run left unwritten comes first (a trial's end, its pause).
  schedule_.require_written(id, resuming ? StudySessionEvent::resume : StudySessionEvent::start);
  const StudySession current = schedule_.study_session(id);
  // A resumed one goes on in its session while that is active, else in a new one.
  if (!session_id && resuming && current.session_id && sessions_.find_active(*current.session_id)) {
    session_id = current.session_id;
  }
  RunPlan plan = schedule_.run_plan(id);
  if (session_id) {
    for (const auto& r : runs_) {
      if (const auto s = r.session.lock(); s && s->info().id == *session_id) {
        throw StudyError(Kind::conflict, "session " + std::to_string(*session_id) + " runs study session " +
                                             std::to_string(r.study_session_id) + " already");
      }
    }
  }
  const auto session = session_for(id, session_id, plan.protocol);
  const std::int64_t live_id = session->info().id;
  try {
    std::unique_ptr<CourseMonitor> course;
    if (plan.protocol.task == Task::driving) {
      course = course_for(plan.protocol, *session);
    } else if (!session->catching()) {
      throw StudyError(Kind::conflict, "session " + std::to_string(live_id) +
                                           " is not in a catching room (start the server with a map that has an arm)");
    }
    if (session_id) require_protocol_tau_v(*session, plan.protocol);
    // A trial no runner ended (its run stopped before the end was written) runs again.
    (void)schedule_.abort_running_trials(id, "its run stopped before the trial's end was written", true, clock_.now());
    plan = schedule_.run_plan(id);
    RunnerParams params = params_;
    params.redo_missed = plan.protocol.redo_missed;
    const bool informed = plan.protocol.instruction == Instruction::informed;
    if (course) {
      // The monitor ends a run at its time limit; the runner's own limit is a backstop.
      params.throw_timeout = course->params().time_limit + std::chrono::seconds(10);
      session->keep_poses(true);
    } else {
      session->set_informed(informed);
    }
    const StudySessionEvent event = resuming ? StudySessionEvent::resume : StudySessionEvent::start;
    (void)schedule_.change_state(id, event);
    schedule_.bind_session(id, live_id);
    runs_.push_back(Run{id, session, std::make_unique<TrialRunner>(std::move(plan.blocks), params), params, "",
                        subject_view(studies_.subject(current.subject_id)), std::move(course), std::nullopt, informed});
    runs_.back().display = json{{"display", display_view(plan.protocol.display, plan.protocol.task)},
                                {"instructions", plan.protocol.display.instructions}};
  } catch (...) {
    // A session made for a start that failed is not left holding the agent.
    if (!session_id) (void)sessions_.end(live_id);
    throw;
  }
}

StudySession StudyRuns::start(std::int64_t id, std::optional<std::int64_t> session_id) {
  if (find(id) != nullptr) throw StudyError(Kind::conflict, "study session " + std::to_string(id) + " runs already");
  // Refused before any check of the teleoperation session when its state does not allow it.
  (void)move(id, schedule_.study_session(id).state, StudySessionEvent::start);
  launch(id, session_id, false);
  return schedule_.study_session(id);
}

StudySession StudyRuns::resume(std::int64_t id, std::optional<std::int64_t> session_id) {
  if (Run* run = find(id)) {
    StudySession s = schedule_.change_state(id, StudySessionEvent::resume);
    run->runner->resume();
    return s;
  }
  (void)move(id, schedule_.study_session(id).state, StudySessionEvent::resume);
  launch(id, session_id, true);
  return schedule_.study_session(id);
}

StudySession StudyRuns::pause(std::int64_t id) {
  StudySession s = schedule_.change_state(id, StudySessionEvent::pause);
  if (Run* run = find(id)) run->runner->pause();
  return s;
}

std::optional<std::string> StudyRuns::redo_refusal_in_run(std::int64_t trial_id, std::int64_t study_session_id,
                                                          std::int64_t block_id) {
  Run* run = find(study_session_id);
  if (run == nullptr) return std::nullopt;  // it runs when the session resumes, in its block's turn
  const RunnerBlock* now = run->runner->block();
  if (now != nullptr && now->id == block_id) return std::nullopt;
  return "trial " + std::to_string(trial_id) + " is of another block than the one study session " +
         std::to_string(study_session_id) + " runs now (" + (now ? now->condition : std::string("none")) +
         "): only a trial of the current block can be redone while it runs";
}

RedoResult StudyRuns::redo(std::int64_t trial_id) {
  Run* run = nullptr;
  RedoResult made = schedule_.redo_trial(trial_id, [&](const Redo& r) {
    if (const auto why = redo_refusal_in_run(trial_id, r.study_session_id, r.block_id))
      throw StudyError(Kind::conflict, *why);
    run = find(r.study_session_id);
  });
  if (run != nullptr) {
    const Trial& t = made.trial;
    (void)run->runner->run_next(t.block_id, RunnerTrial{t.id, t.number, t.set_number, t.recorded});
  }
  return made;
}

StudySession StudyRuns::abort(std::int64_t id) {
  StudySession s = schedule_.change_state(id, StudySessionEvent::abort);
  drop(id, json{{"state", "aborted"}}, true);
  return s;
}

StudySession StudyRuns::go(std::int64_t id) {
  Run* run = find(id);
  const auto session = run != nullptr ? run->session.lock() : nullptr;
  if (!session) {
    throw StudyError(Kind::conflict, "study session " + std::to_string(id) + " is not running: start it first");
  }
  if (const Admission ready = session->mark_operator_ready(); !ready) throw StudyError(Kind::conflict, ready.message());
  return schedule_.study_session(id);
}

json StudyRuns::operator_json(std::int64_t id) {
  Run* run = find(id);
  const auto session = run != nullptr ? run->session.lock() : nullptr;
  return session ? presence_json(session->operator_presence()) : json();
}

void StudyRuns::drop(std::int64_t id, const json& final_view, bool end) {
  const auto it = std::find_if(runs_.begin(), runs_.end(), [id](const Run& r) { return r.study_session_id == id; });
  if (it == runs_.end()) return;
  const auto session = it->session.lock();
  const bool informed = it->informed;
  const bool course = it->course != nullptr;
  runs_.erase(it);
  if (!session) return;
  const std::int64_t live_id = session->info().id;
  if (end && made_session(live_id)) {
    // The study's own session ends with it: the agent is free for the next subject.
    std::erase(made_sessions_, live_id);
    (void)sessions_.end(live_id);
    return;
  }
  session->set_trial_view(final_view);
  if (course) {
    session->keep_poses(false);
    session->set_obstacle_forces(true);
  } else if (informed) {
    session->set_automatic_when_idle(true);
    session->set_assist_system(AssistSystem::A);
  } else {
    // An uninformed subject may still be watching: the arm holds rather than catch by itself.
    session->set_automatic_when_idle(false);
    session->set_assist_system(AssistSystem::A);
  }
}

void StudyRuns::count_ended() {
  // The trial's row and its samples reach the disk together, in the recorder's thread.
  ++trials_ended_;
  durable_tickets_.emplace_back(recorder_.request_durable_flush(), trials_ended_);
}

std::uint64_t StudyRuns::trials_durable() const {
  const std::uint64_t through = recorder_.durable_through();
  auto it = durable_tickets_.begin();
  for (; it != durable_tickets_.end() && it->first <= through; ++it) trials_durable_ = it->second;
  durable_tickets_.erase(durable_tickets_.begin(), it);
  return trials_durable_;
}

bool StudyRuns::gather(Run& run, Session& session, RunnerInputs& in) {
  if (!run.course) {
    const auto status = session.catching_status();
    if (!status) return false;
    in.at_home = status->at_home;
    in.throws_fired = status->throws_fired;
    if (status->last_throw) {
      in.last_throw_number = status->last_throw->throw_number;
      in.last_caught = status->last_throw->caught;
      in.last_closest_m = status->last_throw->closest_m;
    }
    in.catch_attempt = status->assistance.catch_attempt;
    in.detection_remaining_m = status->assistance.remaining_ball_m;
    in.detection_remaining_s = status->assistance.remaining_ball_s;
    return true;
  }
  CourseMonitor& course = *run.course;
  std::optional<CourseResult> result;
  for (const ReportedPose& reported : session.take_poses()) {
    const CoursePose p = course_pose(reported);
    if (course.running() && !result) result = course.update(p, in.now);
    run.last_pose = p;
  }
  if (course.running() && !result) result = course.check_time(in.now);
  if (result) in.run_result_json = result->outcome_json();
  in.at_home = !course.running() && run.last_pose && course.at_start(*run.last_pose);
  return true;
}

void StudyRuns::tick() {
  const auto now = clock_.now();
  // What stopped runs could not write, once the database takes writes again.
  if (schedule_.has_unwritten()) {
    for (auto n = schedule_.write_stopped(); n > 0; --n) count_ended();
  }
  const auto stop = [&](std::int64_t id, StoppedRun how) {
    for (auto n = schedule_.stop_run(id, std::move(how)); n > 0; --n) count_ended();
  };
  // Runs that leave their session: (study session, the consoles' last view, whether it ended).
  std::vector<std::tuple<std::int64_t, json, bool>> done;
  for (Run& run : runs_) {
    const auto session = run.session.lock();
    // (A console's socket may hold an ended session a while: ended is what the registry says.)
    if (!session || sessions_.find_active(session->info().id) != session) {
      // The teleoperation session ended under it: the study session waits, paused, for another.
      stop(run.study_session_id, StoppedRun{"its teleoperation session ended", std::nullopt, true, now});
      done.emplace_back(run.study_session_id, json(), false);
      continue;
    }
    if (const RunnerBlock* block = run.runner->block(); block != nullptr && block->system != run.system) {
      run.system = block->system;
      if (run.course) {
        session->set_obstacle_forces(run.system != "no_forces");
      } else {
        session->set_automatic_when_idle(run.system == "automatic");
        session->set_assist_system(assist_system(run.system).value_or(AssistSystem::A));
      }
    }
    RunnerInputs in;
    in.now = now;
    const OperatorPresence presence = session->operator_presence();
    in.operators = static_cast<int>(presence.connected);
    in.operator_ready = presence.ready;
    if (!gather(run, *session, in)) continue;
    const RunnerActions a = run.runner->step(in);
    std::optional<RunnerActions::Ended> unwritten = a.ended;  // until its row is written
    try {
      if (a.started) {
        schedule_.trial_started(*a.started, now);
        if (run.course) run.course->begin(now);
      }
      if (a.request_throw && !run.course) (void)session->request_throw();
      if (a.ended) {
        // An aborted run has no result to wait for: the robot goes back to the start for its redo.
        if (run.course && !a.ended->completed) run.course->cancel();
        const auto again = schedule_.trial_ended(a.ended->trial_id, *a.ended, now);
        unwritten.reset();
        count_ended();
        if (again) run.runner->replace_current(*again);
      }
      // (A runner resumed with nothing left to run is finished from the start.)
      if (run.runner->finished()) {
        if (schedule_.complete_session(run.study_session_id)) {
          done.emplace_back(run.study_session_id, json{{"state", "completed"}}, true);
          continue;
        }
        // Trials the plan did not hold are still to run (none is left out of a completed session).
        (void)schedule_.abort_running_trials(run.study_session_id, "left running when its run went on", true, now);
        run.runner = std::make_unique<TrialRunner>(schedule_.run_plan(run.study_session_id).blocks, run.params);
      }
    } catch (const std::exception& e) {
      // The database refused a write: stop this run rather than lose track of its trials.
      // A move the trial's state refused (StudyError) is not tried again; a write the database failed is.
      const bool refused = dynamic_cast<const StudyError*>(&e) != nullptr;
      if (refused) unwritten.reset();
      const std::string reason =
          std::string(refused ? "a trial's move was refused: " : "a write to the database failed: ") + e.what();
      stop(run.study_session_id, StoppedRun{reason, unwritten, false, now});
      done.emplace_back(
          run.study_session_id,
          json{{"state", "paused"},
               {"message", "stopped: " + reason + "; it can resume once the database takes writes again"}},
          false);
      continue;
    }
    json view = view_json(run.runner->view(), run.subject, run.course != nullptr, presence);
    view.update(run.display);
    session->set_trial_view(view);
  }
  for (const auto& [id, view, end] : done) drop(id, view, end);
}

}  // namespace leadtime::server::experiments
