#pragma once

// Finding the magenta ball in one camera image by colour segmentation
// (thesis §4.0.1): an HSV band for magenta (the hue band may wrap through
// red), a morphological open (2×2: drops lone pixels and one-pixel lines but
// keeps the far ball, 3 px across and smeared by motion) and close (3×3:
// fills gaps), connected components, and the plausible
// blobs (size, elongation, fill; not cut by the image border) ranked by size.
// The centre of each comes from cv::moments of a soft weight (how saturated
// each pixel of the blob is), which follows the anti-aliased edge of a ball
// only a few pixels across to a fraction of a pixel.
//
// A frame without a plausible ball is a non-detection, never an exception
// and never a NaN. The detector keeps its working images between frames.

#include <array>
#include <cstddef>
#include <cstdint>
#include <opencv2/core.hpp>

namespace leadtime::vision {

// OpenCV's 8-bit HSV: hue 0–179 (degrees / 2), saturation and value 0–255.
// The ball's 0xe629d8 is hue 152, saturation 210. hue_min > hue_max wraps
// through 0 (a band around red).
struct BallColour {
  int hue_min = 138;
  int hue_max = 168;
  int saturation_min = 110;
  int saturation_full = 190;  // the soft weight reaches 1 here
  int value_min = 45;
};

struct BlobLimits {
  // The 35 mm ball at 6 m through a 280 px lens is 1.6 px in radius (8 px²);
  // at 1.2 m, 8 px (200 px²), longer when motion-blurred.
  double min_area_px = 4.0;
  double max_area_px = 2500.0;
  double max_elongation = 3.0;  // major / minor axis of the blob's second moments
  double min_fill = 0.55;       // weight / area of the ellipse of the same moments (a ring, an L: less)
};

enum class Detection : std::uint8_t {
  found,
  no_blob,           // nothing magenta
  implausible_blob,  // magenta, but no blob of a ball's size and shape
  bad_frame,         // empty, wrong size or not 8-bit BGR
};

struct BlobCandidate {
  cv::Point2d centre_px;
  double area_px = 0.0;  // the soft weights' sum: pixels of ball colour, edges counted in part
  double elongation = 1.0;
};

struct DetectionResult {
  static constexpr std::size_t max_candidates = 4;

  Detection verdict = Detection::no_blob;
  std::array<BlobCandidate, max_candidates> candidates{};  // largest first
  std::size_t count = 0;

  [[nodiscard]] bool found() const noexcept { return verdict == Detection::found; }
  [[nodiscard]] const BlobCandidate& best() const noexcept { return candidates[0]; }
};

class BallDetector {
 public:
  BallDetector(cv::Size image_size, const BallColour& colour = {}, const BlobLimits& limits = {});

  [[nodiscard]] DetectionResult detect(const cv::Mat& bgr) noexcept;

  [[nodiscard]] const BallColour& colour() const noexcept { return colour_; }
  // The last frame's mask after morphology (for inspection and tests).
  [[nodiscard]] const cv::Mat& mask() const noexcept { return mask_; }

 private:
  [[nodiscard]] bool hue_in_band(int hue) const noexcept;
  [[nodiscard]] bool measure(int label, const cv::Rect& box, BlobCandidate& out) noexcept;

  cv::Size size_;
  BallColour colour_;
  BlobLimits limits_;
  cv::Mat open_kernel_, close_kernel_;
  // Working images, reused frame to frame.
  cv::Mat hsv_, mask_, wrap_mask_, scratch_, labels_, stats_, centroids_, weights_;
};

}  // namespace leadtime::vision
