#include "tests/subject/console_frames.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "shared/core/error.hpp"

namespace leadtime::subject {

using nlohmann::json;

namespace {

// Reads one kind of frame, naming every field it refuses by its path in the frame.
class Reader {
 public:
  explicit Reader(std::string frame) : frame_(std::move(frame)) {}

  [[noreturn]] void fail(const std::string& path, const std::string& why) const {
    throw Error(frame_ + " frame: " + path + " " + why);
  }

  const json& field(const json& object, const std::string& path, const char* key) const {
    if (!object.is_object()) fail(path, "must be an object");
    const auto it = object.find(key);
    if (it == object.end()) fail(join(path, key), "is required");
    return *it;
  }

  double number(const json& v, const std::string& path, double limit = 1e6) const {
    if (!v.is_number()) fail(path, "must be a number");
    const double x = v.get<double>();
    if (!std::isfinite(x) || std::abs(x) > limit) fail(path, "must be finite, within ±" + short_number(limit));
    return x;
  }

  Eigen::Vector3d vector3(const json& v, const std::string& path, double limit_m) const {
    if (!v.is_array() || v.size() != 3) fail(path, "must be an array of 3 numbers");
    Eigen::Vector3d p;
    for (int i = 0; i < 3; ++i) p[i] = number(v[static_cast<std::size_t>(i)], path + "[" + std::to_string(i) + "]", limit_m);
    return p;
  }

  std::uint32_t count(const json& v, const std::string& path) const {
    if (!v.is_number_integer() || v.get<long long>() < 0 || v.get<long long>() > 0xFFFFFFFFLL)
      fail(path, "must be a whole number from 0 to 4294967295");
    return static_cast<std::uint32_t>(v.get<long long>());
  }

  static std::string join(const std::string& path, const char* key) {
    return path.empty() ? std::string(key) : path + "." + key;
  }

 private:
  static std::string short_number(double x) {
    char b[32];
    std::snprintf(b, sizeof b, "%g", x);
    return b;
  }
  std::string frame_;
};

// A room is at most tens of metres; a throw takes a few seconds.
constexpr double room_limit_m = 1000.0;
constexpr double speed_limit_mps = 1000.0;
constexpr std::size_t trajectory_limit = 200;

SceneFrame scene_frame(const json& j) {
  const Reader r("scene");
  SceneFrame s;
  const auto it = j.find("arm");
  if (it == j.end() || it->is_null()) return s;
  const json& arm = *it;
  const json& base = r.field(arm, "arm", "base");
  const double x = r.number(r.field(base, "arm.base", "x_m"), "arm.base.x_m", room_limit_m);
  const double y = r.number(r.field(base, "arm.base", "y_m"), "arm.base.y_m", room_limit_m);
  const double z = r.number(r.field(base, "arm.base", "z_m"), "arm.base.z_m", room_limit_m);
  const double heading = r.number(r.field(base, "arm.base", "heading_rad"), "arm.base.heading_rad", 100.0);
  const json& links = r.field(arm, "arm", "links");
  const json& home = r.field(arm, "arm", "home_rad");
  if (!links.is_array() || links.size() != 6) r.fail("arm.links", "must be an array of 6 DH rows");
  if (!home.is_array() || home.size() != 6) r.fail("arm.home_rad", "must be an array of 6 numbers");
  const double depth_m = r.number(r.field(r.field(arm, "arm", "can"), "arm.can", "depth_m"), "arm.can.depth_m", 10.0);
  // base_T_link(i) = base_T_link(i−1)·Rz(θi + offset)·Tz(d)·Tx(a)·Rx(α) (docs/console-frames.md).
  Eigen::Isometry3d room_T_tool = Eigen::Translation3d(x, y, z) * Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitZ());
  for (std::size_t i = 0; i < 6; ++i) {
    const std::string path = "arm.links[" + std::to_string(i) + "]";
    const json& l = links[i];
    const double a = r.number(r.field(l, path, "a_m"), path + ".a_m", 100.0);
    const double alpha = r.number(r.field(l, path, "alpha_rad"), path + ".alpha_rad", 100.0);
    const double d = r.number(r.field(l, path, "d_m"), path + ".d_m", 100.0);
    const double offset = r.number(r.field(l, path, "theta_offset_rad"), path + ".theta_offset_rad", 100.0);
    const double q = r.number(home[i], "arm.home_rad[" + std::to_string(i) + "]", 100.0);
    room_T_tool = room_T_tool * Eigen::AngleAxisd(q + offset, Eigen::Vector3d::UnitZ()) *
                  Eigen::Translation3d(0.0, 0.0, d) * Eigen::Translation3d(a, 0.0, 0.0) *
                  Eigen::AngleAxisd(alpha, Eigen::Vector3d::UnitX());
  }
  s.has_arm = true;
  s.home_base_m = room_T_tool.translation();
  s.home_rim_m = s.home_base_m + depth_m * room_T_tool.linear().col(2);
  return s;
}

StateFrame state_frame(const json& j) {
  const Reader r("state");
  StateFrame s;
  if (const auto t = j.find("trial"); t != j.end() && !t->is_null()) {
    const json& state = r.field(*t, "trial", "state");
    if (!state.is_string()) r.fail("trial.state", "must be a string");
    s.trial_state = state.get<std::string>();
  }
  const auto it = j.find("catching");
  if (it == j.end() || it->is_null()) return s;
  const json& c = *it;
  s.catching = true;
  const json& ball = r.field(c, "catching", "ball");
  if (!ball.is_null()) {
    intent::ViewBall b;
    b.position_m = r.vector3(r.field(ball, "catching.ball", "position_m"), "catching.ball.position_m", room_limit_m);
    (void)r.vector3(r.field(ball, "catching.ball", "velocity_mps"), "catching.ball.velocity_mps", speed_limit_mps);
    const json& flying = r.field(ball, "catching.ball", "in_flight");
    if (!flying.is_boolean()) r.fail("catching.ball.in_flight", "must be true or false");
    b.in_flight = flying.get<bool>();
    b.throw_number = r.count(r.field(ball, "catching.ball", "throw_number"), "catching.ball.throw_number");
    s.ball = b;
  }
  const json& trajectory = r.field(c, "catching", "trajectory");
  if (!trajectory.is_null()) {
    if (!trajectory.is_array() || trajectory.size() > trajectory_limit)
      r.fail("catching.trajectory", "must be null or an array of at most " + std::to_string(trajectory_limit) + " samples");
    double previous = -1.0;
    for (std::size_t i = 0; i < trajectory.size(); ++i) {
      const std::string path = "catching.trajectory[" + std::to_string(i) + "]";
      intent::ViewTrajectoryPoint p;
      p.t_s = r.number(r.field(trajectory[i], path, "t_s"), path + ".t_s", 60.0);
      if (p.t_s < 0.0 || p.t_s <= previous) r.fail(path + ".t_s", "must be ≥ 0 and later than the sample before");
      previous = p.t_s;
      p.centre_m = r.vector3(r.field(trajectory[i], path, "centre_m"), path + ".centre_m", room_limit_m);
      s.trajectory.push_back(p);
    }
  }
  const json& last = r.field(c, "catching", "last_throw");
  if (!last.is_null()) s.last_throw = r.count(r.field(last, "catching.last_throw", "throw_number"), "catching.last_throw.throw_number");
  return s;
}

}  // namespace

ConsoleFrame parse_console_frame(const std::string& text) {
  const json j = json::parse(text, nullptr, false);
  if (j.is_discarded()) throw Error("frame: not JSON");
  if (!j.is_object()) throw Error("frame: must be a JSON object");
  const auto type = j.find("type");
  if (type == j.end() || !type->is_string()) throw Error("frame: field 'type' must be a string");
  const std::string kind = type->get<std::string>();
  if (kind == "role") {
    const auto role = j.find("role");
    if (role == j.end() || !role->is_string()) throw Error("role frame: role must be a string");
    return RoleFrame{role->get<std::string>()};
  }
  if (kind == "scene") return scene_frame(j);
  if (kind == "state") return state_frame(j);
  if (kind == "error") {
    const auto m = j.find("message");
    return ErrorFrame{m != j.end() && m->is_string() ? m->get<std::string>() : std::string("(no message)")};
  }
  return OtherFrame{kind};
}

intent::ConsoleView view_of(const StateFrame& frame, double time_s) noexcept {
  intent::ConsoleView v;
  v.time_s = time_s;
  v.ball = frame.ball;
  v.trajectory = frame.trajectory;
  v.last_throw = frame.last_throw;
  return v;
}

std::string arm_target_frame(std::int64_t seq, double client_time_ms, const Eigen::Vector3d& base_m) {
  char b[256];
  std::snprintf(b, sizeof b,
                R"({"type":"arm_target","seq":%lld,"client_time_ms":%.3f,"base_m":[%.6f,%.6f,%.6f],"source":"synthetic"})",
                static_cast<long long>(seq), client_time_ms, base_m.x(), base_m.y(), base_m.z());
  return b;
}

}  // namespace leadtime::subject
