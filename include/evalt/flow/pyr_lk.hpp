#pragma once
/// @file
/// Pyramidal Lucas-Kanade between consecutive edge images (thesis section 4.3.1).

#include <cstdint>
#include <span>
#include <vector>

#include <opencv2/core/mat.hpp>
#include <opencv2/core/types.hpp>

#include "evalt/flow/flow_field.hpp"

namespace evalt {

/// PyrLK's parameters. Defaults are the thesis' values.
struct PyrLKConfig {
  /// Search window (width, height), pixels, each 5..201 (thesis: 50x50).
  cv::Size window{50, 50};
  /// Pyramid levels including the full-resolution base, 1..8 (OpenCV's maxLevel = levels - 1).
  /// The thesis' "5 levels" is read as five images; at 640x480 the fifth is 40x30.
  int levels = 5;
  /// Iterations per level, >= 1.
  int max_iterations = 40;
  /// Stop a level when the update is below this, pixels, > 0.
  double epsilon = 0.01;
  /// Minimum eigenvalue of the spatial gradient matrix (normalised by the window area, as
  /// OpenCV defines it) below which a feature is not tracked, >= 0.
  double min_eigen_threshold = 1e-4;
  /// A track must end within this many pixels (Chebyshev distance) of a non-zero pixel of the
  /// current edge image, i.e. near an event; -1 disables the check. LK's own test looks only at
  /// the previous image's gradients, so without this a feature tracked into a blank slice is
  /// reported as found, with garbage displacement.
  int end_support_radius_px = 2;
};

/// An image pyramid as OpenCV's LK consumes it: per level the image and its Scharr
/// derivatives (CV_16SC2, interleaved dx, dy), each a view into a buffer with a zero border as
/// wide as the window.
struct Pyramid {
  std::vector<cv::Mat> levels;   ///< image 0, derivatives 0, image 1, derivatives 1, ...
  std::vector<cv::Mat> storage;  ///< the bordered buffers behind `levels`, reused between builds

  /// Number of resolution levels, the base included.
  int size() const noexcept { return static_cast<int>(levels.size() / 2); }
};

/// Wraps `cv::calcOpticalFlowPyrLK` from the previous edge image to the current one.
///
/// Unlike calling OpenCV directly with two images, every image's pyramid is built exactly once:
/// the current pyramid is kept and becomes the previous one for the next pair, and the pyramid
/// buffers are reused from slice to slice. A track OpenCV reports as found but whose end point
/// is not finite or leaves the image is marked not tracked.
///
/// The pyramid is built here rather than by `cv::buildOpticalFlowPyramid`, which stops adding
/// levels once a level would not exceed the window: with the thesis' 50x50 window at 640x480 it
/// builds 4 levels, not 5, and then loses 40 px diagonal motions (22-49 % of features tracked in
/// the tests' scenes against 100 % with five levels). Our levels continue below the window size,
/// padded with zeros, which is what an edge image's background is.
class PyrLK final {
public:
  using Config = PyrLKConfig;

  /// Validates the config; throws `ConfigError` with the bad value.
  explicit PyrLK(Config config = {});

  /// Builds `image`'s pyramid (one per image; safe to call from another thread than `track`
  /// on a different pyramid).
  void build_pyramid(const cv::Mat& image, Pyramid& pyramid) const;

  /// Tracks `points` (in the image of `from`) into the image of `to`; replaces `out.vectors`,
  /// one vector per point in order. Leaves `out`'s times alone.
  void track(const Pyramid& from, const Pyramid& to, std::span<const cv::Point2f> points, FlowField& out);

  /// The streaming form: builds `image`'s pyramid, tracks `points` (found in the previous image)
  /// into it, and keeps it as the previous image for the next call. Returns false, with
  /// `out` empty, on the first call (no previous image). `t_mid` is the slice's mid-time.
  bool process(const cv::Mat& image, std::int64_t t_mid, std::span<const cv::Point2f> points, FlowField& out);

  const Config& config() const noexcept { return config_; }

private:
  bool supported(const cv::Mat& image, cv::Point2f p) const noexcept;

  Config config_;
  Pyramid previous_, current_;
  std::int64_t previous_t_ = 0;
  bool has_previous_ = false;
  std::vector<cv::Point2f> next_points_;
  std::vector<unsigned char> status_;
  std::vector<float> errors_;
};

}  // namespace evalt
