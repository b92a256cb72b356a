#include "robot_agent/vision/ball_detector.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>

namespace leadtime::vision {

BallDetector::BallDetector(cv::Size image_size, const BallColour& colour, const BlobLimits& limits)
    : size_(image_size),
      colour_(colour),
      limits_(limits),
      open_kernel_(cv::getStructuringElement(cv::MORPH_RECT, {2, 2})),
      close_kernel_(cv::getStructuringElement(cv::MORPH_RECT, {3, 3})) {
  hsv_.create(size_, CV_8UC3);
  mask_.create(size_, CV_8U);
  wrap_mask_.create(size_, CV_8U);
  scratch_.create(size_, CV_8U);
  labels_.create(size_, CV_32S);
  weights_.create(size_, CV_32F);
}

bool BallDetector::hue_in_band(int hue) const noexcept {
  return colour_.hue_min <= colour_.hue_max ? hue >= colour_.hue_min && hue <= colour_.hue_max
                                            : hue >= colour_.hue_min || hue <= colour_.hue_max;
}

DetectionResult BallDetector::detect(const cv::Mat& bgr) noexcept {
  DetectionResult result;
  if (bgr.empty() || bgr.type() != CV_8UC3 || bgr.size() != size_) {
    result.verdict = Detection::bad_frame;
    return result;
  }
  try {
    cv::cvtColor(bgr, hsv_, cv::COLOR_BGR2HSV);
    const cv::Scalar high(colour_.hue_max, 255, 255);
    if (colour_.hue_min <= colour_.hue_max) {
      cv::inRange(hsv_, cv::Scalar(colour_.hue_min, colour_.saturation_min, colour_.value_min), high, mask_);
    } else {  // the band wraps through hue 0
      cv::inRange(hsv_, cv::Scalar(colour_.hue_min, colour_.saturation_min, colour_.value_min),
                  cv::Scalar(179, 255, 255), mask_);
      cv::inRange(hsv_, cv::Scalar(0, colour_.saturation_min, colour_.value_min), high, wrap_mask_);
      cv::bitwise_or(mask_, wrap_mask_, mask_);
    }
    cv::morphologyEx(mask_, scratch_, cv::MORPH_OPEN, open_kernel_);
    cv::morphologyEx(scratch_, mask_, cv::MORPH_CLOSE, close_kernel_);

    const int labels = cv::connectedComponentsWithStats(mask_, labels_, stats_, centroids_, 8, CV_32S);
    if (labels <= 1) return result;  // background only
    result.verdict = Detection::implausible_blob;
    for (int label = 1; label < labels; ++label) {
      const int area = stats_.at<int>(label, cv::CC_STAT_AREA);
      const cv::Rect box(stats_.at<int>(label, cv::CC_STAT_LEFT), stats_.at<int>(label, cv::CC_STAT_TOP),
                         stats_.at<int>(label, cv::CC_STAT_WIDTH), stats_.at<int>(label, cv::CC_STAT_HEIGHT));
      if (area < limits_.min_area_px || area > limits_.max_area_px) continue;
      // A blob cut by the border has its centre in the wrong place.
      if (box.x <= 0 || box.y <= 0 || box.x + box.width >= size_.width || box.y + box.height >= size_.height) continue;
      BlobCandidate c;
      if (!measure(label, box, c)) continue;
      // Keep the largest few, largest first.
      std::size_t at = result.count;
      while (at > 0 && result.candidates[at - 1].area_px < c.area_px) --at;
      if (at >= DetectionResult::max_candidates) continue;
      const std::size_t last = std::min(result.count, DetectionResult::max_candidates - 1);
      for (std::size_t k = last; k > at; --k) result.candidates[k] = result.candidates[k - 1];
      result.candidates[at] = c;
      result.count = std::min(result.count + 1, DetectionResult::max_candidates);
    }
    if (result.count > 0) result.verdict = Detection::found;
  } catch (...) {  // OpenCV refusing something it should not: a non-detection, not a crash
    result = DetectionResult{};
    result.verdict = Detection::bad_frame;
  }
  return result;
}

// Soft-weighted moments of one blob: pixels of the blob (and a two-pixel
// rim, where the anti-aliased edge falls and the open may have cut) weighted
// by their saturation.
bool BallDetector::measure(int label, const cv::Rect& box, BlobCandidate& out) noexcept {
  const cv::Rect roi = (box + cv::Size(4, 4) - cv::Point(2, 2)) & cv::Rect({0, 0}, size_);
  const float span = static_cast<float>(std::max(1, colour_.saturation_full - colour_.saturation_min / 2));
  for (int y = roi.y; y < roi.y + roi.height; ++y) {
    const auto* hsv = hsv_.ptr<cv::Vec3b>(y);
    const auto* lab = labels_.ptr<int>(y);
    auto* w = weights_.ptr<float>(y);
    for (int x = roi.x; x < roi.x + roi.width; ++x) {
      const cv::Vec3b& p = hsv[x];
      float weight = 0.0F;
      if ((lab[x] == label || lab[x] == 0) && hue_in_band(p[0]) && p[2] >= colour_.value_min / 2) {
        weight =
            std::clamp((static_cast<float>(p[1]) - static_cast<float>(colour_.saturation_min / 2)) / span, 0.0F, 1.0F);
      }
      w[x] = weight;
    }
  }
  const cv::Moments m = cv::moments(weights_(roi), false);
  if (!(m.m00 > 1e-6)) return false;
  const double cx = m.m10 / m.m00;
  const double cy = m.m01 / m.m00;
  // Covariance of the weights: its eigenvalues give the blob's axes.
  const double a = m.mu20 / m.m00, b = m.mu11 / m.m00, c = m.mu02 / m.m00;
  const double mean = 0.5 * (a + c);
  const double spread = std::sqrt(std::max(0.0, 0.25 * (a - c) * (a - c) + b * b));
  const double major = mean + spread, minor = std::max(mean - spread, 1e-9);
  out.centre_px = {roi.x + cx, roi.y + cy};
  out.area_px = m.m00;
  out.elongation = std::sqrt(major / minor);
  // A filled ellipse with these moments has area 4π·sqrt(major·minor).
  const double fill = m.m00 / (4.0 * std::numbers::pi * std::sqrt(major * minor));
  if (!std::isfinite(out.centre_px.x) || !std::isfinite(out.centre_px.y) || !std::isfinite(out.elongation))
    return false;
  return out.elongation <= limits_.max_elongation && fill >= limits_.min_fill;
}

}  // namespace leadtime::vision
