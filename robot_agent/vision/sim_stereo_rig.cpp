#include "robot_agent/vision/sim_stereo_rig.hpp"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

namespace leadtime::vision {
namespace {

struct Disc {
  cv::Point2d centre_px;
  double radius_px = 0.0;
};

std::uint64_t splitmix(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

}  // namespace

SimStereoRig::SimStereoRig(const StereoCalibration& calibration, const SimScene& scene, const SimCameraParams& params)
    : params_(params),
      geometry_(calibration),
      left_(geometry_.camera(Side::left), calibration.image_size, scene),
      right_(geometry_.camera(Side::right), calibration.image_size, scene) {}

cv::Mat SimStereoRig::render(Side side, std::chrono::nanoseconds time, const BallPath& ball,
                             std::uint64_t frame_index) const {
  const SimRoomView& room = view(side);
  const CameraModel& cam = geometry_.camera(side);
  const cv::Size size = geometry_.image_size();
  cv::Mat image = room.background().clone();

  // Where the ball is at each instant of the exposure.
  const int steps = std::max(1, params_.blur_steps);
  const double r = params_.ball_radius_m;
  std::vector<Disc> discs;
  std::optional<Eigen::Vector3d> middle;
  for (int k = 0; k < steps; ++k) {
    const auto at = time - params_.exposure / 2 + params_.exposure * (2 * k + 1) / (2 * steps);
    const auto p = ball ? ball(at) : std::nullopt;
    if (!p) continue;
    if (!middle || 2 * k < steps) middle = p;
    const Eigen::Vector3d c = cam.camera_T_room * *p;
    if (c.z() < 0.05 + r) continue;  // at or behind the lens
    const auto centre = cam.project(c);
    const auto ex = cam.project(c + r * Eigen::Vector3d::UnitX());
    const auto ey = cam.project(c + r * Eigen::Vector3d::UnitY());
    if (!centre || !ex || !ey) continue;
    discs.push_back({*centre, 0.5 * (cv::norm(*ex - *centre) + cv::norm(*ey - *centre))});
  }

  if (!discs.empty()) {
    cv::Rect box;
    for (const Disc& d : discs) {
      const cv::Point lo(static_cast<int>(std::floor(d.centre_px.x - d.radius_px)) - 1,
                         static_cast<int>(std::floor(d.centre_px.y - d.radius_px)) - 1);
      const cv::Point hi(static_cast<int>(std::ceil(d.centre_px.x + d.radius_px)) + 2,
                         static_cast<int>(std::ceil(d.centre_px.y + d.radius_px)) + 2);
      box |= cv::Rect(lo, hi);
    }
    box &= cv::Rect({0, 0}, size);
    if (box.area() > 0) {
      // Coverage of each pixel: the share of sub-samples inside the disc, over all instants.
      cv::Mat coverage = cv::Mat::zeros(box.size(), CV_32F);
      const int ss = std::max(1, params_.supersampling);
      const float share = 1.0F / static_cast<float>(ss * ss * steps);
      for (const Disc& d : discs) {
        const double r2 = d.radius_px * d.radius_px;
        const int v0 = std::max(box.y, static_cast<int>(std::floor(d.centre_px.y - d.radius_px)) - 1);
        const int v1 = std::min(box.y + box.height - 1, static_cast<int>(std::ceil(d.centre_px.y + d.radius_px)) + 1);
        const int u0 = std::max(box.x, static_cast<int>(std::floor(d.centre_px.x - d.radius_px)) - 1);
        const int u1 = std::min(box.x + box.width - 1, static_cast<int>(std::ceil(d.centre_px.x + d.radius_px)) + 1);
        for (int v = v0; v <= v1; ++v) {
          auto* row = coverage.ptr<float>(v - box.y);
          for (int u = u0; u <= u1; ++u) {
            int inside = 0;
            for (int j = 0; j < ss; ++j) {
              const double dy = v + (j + 0.5) / ss - 0.5 - d.centre_px.y;
              for (int i = 0; i < ss; ++i) {
                const double dx = u + (i + 0.5) / ss - 0.5 - d.centre_px.x;
                inside += dx * dx + dy * dy <= r2;
              }
            }
            row[u - box.x] += static_cast<float>(inside) * share;
          }
        }
      }
      const cv::Vec3f lit = params_.ball_bgr * static_cast<float>(room.ball_light(*middle));
      for (int v = box.y; v < box.y + box.height; ++v) {
        auto* px = image.ptr<cv::Vec3f>(v);
        const auto* row = coverage.ptr<float>(v - box.y);
        for (int u = box.x; u < box.x + box.width; ++u) {
          const float a = row[u - box.x];
          if (a <= 0.0F) continue;
          px[u] = px[u] * (1.0F - a) + lit * (room.vignette({double(u), double(v)}) * a);
        }
      }
    }
  }

  if (params_.noise_sigma > 0.0) {
    const auto stream = splitmix(splitmix(params_.seed) ^ (frame_index * 2 + (side == Side::left ? 0 : 1)));
    cv::RNG rng(stream);
    cv::Mat noise(size, CV_32FC3);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, params_.noise_sigma);
    image += noise;
  }
  cv::Mat out;
  image.convertTo(out, CV_8UC3);  // rounds and saturates to 0–255
  return out;
}

StereoFrame SimStereoRig::render_pair(std::chrono::nanoseconds time, const BallPath& ball,
                                      std::uint64_t frame_index) const {
  StereoFrame f;
  f.left = render(Side::left, time, ball, frame_index);
  f.right = render(Side::right, time, ball, frame_index);
  f.time = time;
  f.index = frame_index;
  return f;
}

SimulatedCameraSource::SimulatedCameraSource(std::shared_ptr<const SimStereoRig> rig, BallPath ball,
                                             std::chrono::nanoseconds start, std::uint64_t frames,
                                             std::chrono::nanoseconds period)
    : rig_(std::move(rig)), ball_(std::move(ball)), start_(start), period_(period), frames_(frames) {}

bool SimulatedCameraSource::grab(StereoFrame& frame) {
  if (next_ >= frames_) return false;
  frame = rig_->render_pair(start_ + period_ * static_cast<std::int64_t>(next_), ball_, next_);
  ++next_;
  return true;
}

}  // namespace leadtime::vision
