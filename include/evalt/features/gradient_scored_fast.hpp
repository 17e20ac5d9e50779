#pragma once
/// @file
/// Corner detection on edge images: FAST ranked by gradient magnitude (thesis section 4.3.3).

#include <cstdint>
#include <vector>

#include <opencv2/core/mat.hpp>
#include <opencv2/core/types.hpp>

namespace cv {
class FastFeatureDetector;
}

namespace evalt {

/// GradientScoredFast's parameters. Defaults are the thesis' values.
struct GradientScoredFastConfig {
  /// FAST intensity threshold, 1..254. With the count encoding (background 0, w per event)
  /// a threshold below w fires on single-event edges: the thesis' 90 against w = 100 does.
  int threshold = 90;
  /// FAST non-maximum suppression (on FAST's own score, before gradient ranking). Off by
  /// default: edge images are plateaus of equal values (w, 2w, 255), neighbouring corners get
  /// equal FAST scores, and OpenCV's suppression, which keeps only strict maxima, then removes
  /// them all (a filled rectangle keeps none of its corners). Ranking and the optional spacing
  /// below do the thinning instead.
  bool nonmax_suppression = false;
  /// Corners kept per image, >= 1 (thesis: 150).
  int max_corners = 150;
  /// Minimum distance between kept corners, pixels, >= 0; 0 turns spacing off (the thesis'
  /// behaviour). With spacing on, a corner is skipped when a better one lies closer.
  float min_distance_px = 0.0f;
};

/// FAST on the edge image with the edge image itself as mask, each corner scored by the Sobel
/// gradient magnitude at its own pixel (a 3x3 evaluation at the point, not a full-image Sobel),
/// and the best `max_corners` kept.
///
/// Why: FAST's own threshold gives either too few or too many corners on edge images (thesis
/// figure 4.12); a low threshold plus ranking gives a constant count at a fraction of the cost of
/// Shi-Tomasi (`cv::goodFeaturesToTrack`). Selection is by partial sort; ties are broken by
/// row, then column, so the result never depends on timing or thread count.
///
/// One instance holds reusable buffers: use one per thread.
class GradientScoredFast final {
public:
  using Config = GradientScoredFastConfig;

  /// Validates the config; throws `ConfigError` with the bad value.
  explicit GradientScoredFast(Config config = {});
  ~GradientScoredFast();
  GradientScoredFast(GradientScoredFast&&) noexcept;
  GradientScoredFast& operator=(GradientScoredFast&&) noexcept;

  /// Replaces `corners` with at most `max_corners` corners of `edge_image` (CV_8UC1), sorted by
  /// decreasing score; `scores`, when given, receives the matching gradient magnitudes.
  /// Corners lie on non-zero pixels, at integer coordinates, at least 3 px from the border.
  /// Throws `ConfigError` when the image is not CV_8UC1.
  void detect(const cv::Mat& edge_image, std::vector<cv::Point2f>& corners, std::vector<float>* scores = nullptr);

  /// Keeps at most `n` corners from the next call on, 1..`config().max_corners` (clamped):
  /// load shedding's lever on the tracking's cost, which grows with the corners.
  void set_corner_budget(int n) noexcept;
  /// The corners the next call keeps at most.
  int corner_budget() const noexcept { return budget_; }

  const Config& config() const noexcept { return config_; }

private:
  void keep_spaced(std::vector<cv::Point2f>& corners, std::vector<float>* scores, cv::Size size);

  Config config_;
  int budget_;  // config_.max_corners unless shedding lowered it
  cv::Ptr<cv::FastFeatureDetector> fast_;
  std::vector<cv::KeyPoint> keypoints_;
  std::vector<std::uint64_t> candidates_;  // ranking keys (score, row, column), see the source
  std::vector<std::int32_t> grid_;
};

}  // namespace evalt
