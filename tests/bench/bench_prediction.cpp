// bench_prediction: how far from the truth is what the operator sees?
//
// Drives a scripted slalom at up to 1.5 m/s through the whole predictive loop
// (SessionCore ↔ emulated links ↔ AgentCore with the simulated robot's default
// imperfections) on a virtual clock, for three link profiles. At every
// millisecond it compares, with the robot's true pose at the execution time
// of the command issued then (now + τv), three things the console could show:
//   delayed   the newest odometry as received, placed in the world frame with
//             the laser localization (odometry alone drifts off the map)
//   dead      dead reckoning from it with its own speed and turn rate
//   leadtime  the Smith predictor's corrected prediction
// Prints one JSON object per line and writes a PNG plot of the error over time
// for the intercontinental profile.
//
//   build/tests/bench_prediction [--seconds 60] [--plot FILE.png]

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "tests/support/closed_loop.hpp"

namespace {

using namespace std::chrono_literals;
using leadtime::testing::ClosedLoop;
using std::chrono::nanoseconds;

struct Profile {
  const char* name;
  const char* link;          // the same emulation both ways, other seeds
  std::chrono::milliseconds virtual_delay;  // covers the one-way delay's far tail
};

struct Errors {
  std::vector<double> position_m;
  std::vector<double> heading_rad;
};

struct Series {
  std::vector<double> t_s;
  std::vector<double> delayed, dead, leadtime;
};

double heading_error(double a, double b) { return std::abs(leadtime::drive::wrap_angle(a - b)); }

void print_line(const char* profile, const char* method, const Errors& e) {
  std::vector<double> sorted = e.position_m;
  std::sort(sorted.begin(), sorted.end());
  double sq = 0, hq = 0;
  for (const double v : e.position_m) sq += v * v;
  for (const double v : e.heading_rad) hq += v * v;
  const double n = static_cast<double>(e.position_m.size());
  const double p95 = sorted[static_cast<std::size_t>(0.95 * (n - 1))];
  std::printf("{\"profile\":\"%s\",\"method\":\"%s\",\"rms_pos_m\":%.4f,\"p95_pos_m\":%.4f,\"rms_heading_rad\":%.4f,"
              "\"samples\":%zu}\n",
              profile, method, std::sqrt(sq / n), p95, std::sqrt(hq / n), e.position_m.size());
}

void plot(const Series& s, const std::string& file, const char* title) {
  const int w = 1200, h = 500, left = 70, right = 20, top = 60, bottom = 50;
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  const double t_max = s.t_s.back();
  double e_max = 0.0;
  for (const double v : s.delayed) e_max = std::max(e_max, v);
  e_max = std::ceil(e_max * 10.0) / 10.0;
  const auto px = [&](double t, double e) {
    return cv::Point(left + static_cast<int>((w - left - right) * t / t_max),
                     h - bottom - static_cast<int>((h - top - bottom) * std::min(e, e_max) / e_max));
  };
  for (int i = 0; i <= 5; ++i) {
    const double e = e_max * i / 5.0;
    cv::line(img, px(0, e), px(t_max, e), cv::Scalar(225, 225, 225));
    cv::putText(img, cv::format("%.2f m", e), cv::Point(5, px(0, e).y + 4), cv::FONT_HERSHEY_SIMPLEX, 0.4, {80, 80, 80});
  }
  for (int t = 0; t <= static_cast<int>(t_max); t += 10) {
    cv::putText(img, cv::format("%d s", t), cv::Point(px(t, 0).x - 10, h - bottom + 20), cv::FONT_HERSHEY_SIMPLEX, 0.4,
                {80, 80, 80});
  }
  const auto curve = [&](const std::vector<double>& e, const cv::Scalar& colour) {
    for (std::size_t i = 1; i < e.size(); i += 1) cv::line(img, px(s.t_s[i - 1], e[i - 1]), px(s.t_s[i], e[i]), colour, 1, cv::LINE_AA);
  };
  curve(s.delayed, {60, 60, 220});
  curve(s.dead, {40, 160, 240});
  curve(s.leadtime, {160, 90, 20});
  cv::putText(img, title, cv::Point(left, 25), cv::FONT_HERSHEY_SIMPLEX, 0.55, {0, 0, 0}, 1, cv::LINE_AA);
  cv::putText(img, "delayed measurement", cv::Point(left, 48), cv::FONT_HERSHEY_SIMPLEX, 0.45, {60, 60, 220});
  cv::putText(img, "dead reckoning", cv::Point(left + 190, 48), cv::FONT_HERSHEY_SIMPLEX, 0.45, {40, 160, 240});
  cv::putText(img, "Leadtime predictor", cv::Point(left + 340, 48), cv::FONT_HERSHEY_SIMPLEX, 0.45, {160, 90, 20});
  cv::imwrite(file, img);
}

}  // namespace

int main(int argc, char** argv) {
  double seconds = 60.0;
  std::string plot_file = "prediction_error_intercontinental.png";
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--seconds") == 0 && i + 1 < argc) {
      seconds = std::atof(argv[++i]);
    } else if (std::strcmp(argv[i], "--plot") == 0 && i + 1 < argc) {
      plot_file = argv[++i];
    } else {
      std::fprintf(stderr, "usage: bench_prediction [--seconds S (10..3600)] [--plot FILE.png]\n");
      return 2;
    }
  }
  if (!(seconds >= 10.0 && seconds <= 3600.0)) {
    std::fprintf(stderr, "bench_prediction: --seconds must be from 10 to 3600\n");
    return 2;
  }

  const Profile profiles[] = {
      {"lan", "lan", 50ms},
      {"intercontinental", "intercontinental", 250ms},
      {"geostationary", "geostationary", 700ms},
  };
  for (const auto& profile : profiles) {
    ClosedLoop loop;
    loop.config.virtual_delay = profile.virtual_delay;
    const std::string spec = profile.link;
    loop.up_profile = leadtime::link::LinkProfile::parse(spec + ",seed=11");
    loop.down_profile = leadtime::link::LinkProfile::parse(spec + ",seed=12");
    loop.start();

    // What each method showed for an instant (ms of server time), and the truth there.
    struct Shown {
      double dx, dy, dh;  // delayed
      double rx, ry, rh;  // dead reckoning
      double px, py, ph;  // predictor
    };
    std::map<long, Shown> shown;
    Errors delayed, dead, predicted;
    Series series;
    const nanoseconds t0 = loop.now;
    const auto total = std::chrono::duration_cast<nanoseconds>(std::chrono::duration<double>(seconds));
    loop.run(total, [&] {
      const double t = std::chrono::duration<double>(loop.now - t0).count();
      if ((loop.now - t0) % 50ms == 0ns) {
        // A slalom whose speed also varies, up to 1.5 m/s.
        loop.input(1.1 + 0.4 * std::sin(2.0 * std::numbers::pi * t / 15.0), 1.2 * std::sin(2.0 * std::numbers::pi * t / 5.0));
      }
      const auto snap = loop.session->snapshot(loop.now);
      const auto& m = snap.measured;
      const auto target = snap.prediction.time;
      Shown s{};
      const auto world = snap.prediction.odometry_to_world({m.x_m, m.y_m, m.heading_rad});
      s.dx = world.x_m;
      s.dy = world.y_m;
      s.dh = world.heading_rad;
      // Dead reckoning: the measurement carried forward at its own speed and turn rate.
      const double horizon =
          std::chrono::duration<double>(target - loop.session->clock_sync().to_server(m.measured_at)).count();
      leadtime::drive::State dr{world.x_m, world.y_m, world.heading_rad, m.speed_mps, m.turn_rate_radps};
      leadtime::drive::move_along_arc(dr, m.speed_mps * horizon, m.turn_rate_radps * horizon);
      s.rx = dr.x_m;
      s.ry = dr.y_m;
      s.rh = dr.heading_rad;
      s.px = snap.prediction.corrected.x_m;
      s.py = snap.prediction.corrected.y_m;
      s.ph = snap.prediction.corrected.heading_rad;
      shown[static_cast<long>(target / 1ms)] = s;

      // The truth now (server time), for what was shown τv ago.
      const auto it = shown.find(static_cast<long>(loop.now / 1ms));
      if (it == shown.end() || t < 5.0) return;
      const auto& truth = loop.robot->truth();
      const Shown& v = it->second;
      const double ed = std::hypot(v.dx - truth.x_m, v.dy - truth.y_m);
      const double er = std::hypot(v.rx - truth.x_m, v.ry - truth.y_m);
      const double ep = std::hypot(v.px - truth.x_m, v.py - truth.y_m);
      delayed.position_m.push_back(ed);
      dead.position_m.push_back(er);
      predicted.position_m.push_back(ep);
      delayed.heading_rad.push_back(heading_error(v.dh, truth.heading_rad));
      dead.heading_rad.push_back(heading_error(v.rh, truth.heading_rad));
      predicted.heading_rad.push_back(heading_error(v.ph, truth.heading_rad));
      if ((loop.now - t0) % 20ms == 0ns) {
        series.t_s.push_back(t);
        series.delayed.push_back(ed);
        series.dead.push_back(er);
        series.leadtime.push_back(ep);
      }
      shown.erase(shown.begin(), std::next(it));
    });
    print_line(profile.name, "delayed", delayed);
    print_line(profile.name, "dead_reckoning", dead);
    print_line(profile.name, "leadtime", predicted);
    if (std::strcmp(profile.name, "intercontinental") == 0) {
      plot(series, plot_file,
           "position error, intercontinental link (150 ms +- 30, 2 % loss), virtual delay 250 ms, slalom up to 1.5 m/s");
    }
  }
  return 0;
}
