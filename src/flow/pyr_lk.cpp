#include "evalt/flow/pyr_lk.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "evalt/core/error.hpp"

namespace evalt {

PyrLK::PyrLK(Config config) : config_(config) {
  const cv::Size w = config_.window;
  if (w.width < 5 || w.height < 5 || w.width > 201 || w.height > 201) {
    throw ConfigError("PyrLK: window must be 5..201 px on each side, got " + std::to_string(w.width) + "x" +
                      std::to_string(w.height));
  }
  if (config_.levels < 1 || config_.levels > 8) {
    throw ConfigError("PyrLK: levels must be 1..8, got " + std::to_string(config_.levels));
  }
  if (config_.max_iterations < 1) {
    throw ConfigError("PyrLK: max_iterations must be >= 1, got " + std::to_string(config_.max_iterations));
  }
  if (!(config_.epsilon > 0)) throw ConfigError("PyrLK: epsilon must be > 0, got " + number_text(config_.epsilon));
  if (config_.end_support_radius_px < -1 || config_.end_support_radius_px > 50) {
    throw ConfigError("PyrLK: end_support_radius_px must be -1..50, got " +
                      std::to_string(config_.end_support_radius_px));
  }
  if (!(config_.min_eigen_threshold >= 0)) {
    throw ConfigError("PyrLK: min_eigen_threshold must be >= 0, got " + number_text(config_.min_eigen_threshold));
  }
}

namespace {

/// The inner `size` view of `storage`, a buffer with a zero border of `border` on each side.
/// The buffer is allocated and zeroed only when its size or type changes; later builds write
/// the inner part alone, so the border stays zero without being cleared again.
cv::Mat bordered_view(cv::Mat& storage, cv::Size size, int type, cv::Size border) {
  const cv::Size full(size.width + 2 * border.width, size.height + 2 * border.height);
  if (storage.size() != full || storage.type() != type) {
    storage.create(full, type);
    storage.setTo(cv::Scalar::all(0));
  }
  return storage(cv::Rect(border.width, border.height, size.width, size.height));
}

/// Scharr derivatives of `level` (a view inside a zero border of at least one pixel), written
/// interleaved (dx, dy) into `deriv` (CV_16SC2, same size): the layout OpenCV's tracker reads.
/// One pass, no border branches (the zero border is read as the background it stands for),
/// and plain loops the compiler vectorises on x86-64 and aarch64 alike.
void scharr_interleaved(const cv::Mat& level, cv::Mat& deriv) {
  const int w = level.cols;
  for (int y = 0; y < level.rows; ++y) {
    const std::uint8_t* r0 = level.ptr<std::uint8_t>(y) - level.step[0];
    const std::uint8_t* r1 = level.ptr<std::uint8_t>(y);
    const std::uint8_t* r2 = level.ptr<std::uint8_t>(y) + level.step[0];
    std::int16_t* out = deriv.ptr<std::int16_t>(y);
    for (int x = 0; x < w; ++x) {
      const int dx = 3 * (r0[x + 1] - r0[x - 1]) + 10 * (r1[x + 1] - r1[x - 1]) + 3 * (r2[x + 1] - r2[x - 1]);
      const int dy = 3 * (r2[x - 1] - r0[x - 1]) + 10 * (r2[x] - r0[x]) + 3 * (r2[x + 1] - r0[x + 1]);
      out[2 * x] = static_cast<std::int16_t>(dx);
      out[2 * x + 1] = static_cast<std::int16_t>(dy);
    }
  }
}

}  // namespace

void PyrLK::build_pyramid(const cv::Mat& image, Pyramid& pyramid) const {
  if (image.type() != CV_8UC1 || image.empty()) {
    throw ConfigError("PyrLK: images must be non-empty CV_8UC1, got type " + std::to_string(image.type()));
  }
  int levels = 1;
  for (cv::Size s = image.size(); levels < config_.levels && std::min(s.width, s.height) >= 16; ++levels) {
    s = cv::Size((s.width + 1) / 2, (s.height + 1) / 2);
  }
  pyramid.levels.resize(2 * static_cast<std::size_t>(levels));
  pyramid.storage.resize(2 * static_cast<std::size_t>(levels));
  cv::Size size = image.size();
  for (std::size_t l = 0; l < static_cast<std::size_t>(levels); ++l) {
    // The image, copied (the pyramid must never alias the caller's buffer, which the caller
    // reuses for the next slice), inside a zero border as wide as the window.
    cv::Mat level = bordered_view(pyramid.storage[2 * l], size, CV_8UC1, config_.window);
    if (l == 0) {
      image.copyTo(level);
    } else {
      cv::pyrDown(pyramid.levels[2 * (l - 1)], level, size);
    }
    pyramid.levels[2 * l] = level;
    cv::Mat deriv = bordered_view(pyramid.storage[2 * l + 1], size, CV_16SC2, config_.window);
    scharr_interleaved(level, deriv);
    pyramid.levels[2 * l + 1] = deriv;
    size = cv::Size((size.width + 1) / 2, (size.height + 1) / 2);
  }
}

bool PyrLK::supported(const cv::Mat& image, cv::Point2f p) const noexcept {
  const int r = config_.end_support_radius_px;
  if (r < 0) return true;
  const int cx = static_cast<int>(std::lround(p.x)), cy = static_cast<int>(std::lround(p.y));
  for (int y = std::max(0, cy - r); y <= std::min(image.rows - 1, cy + r); ++y) {
    const std::uint8_t* row = image.ptr<std::uint8_t>(y);
    for (int x = std::max(0, cx - r); x <= std::min(image.cols - 1, cx + r); ++x) {
      if (row[x] != 0) return true;
    }
  }
  return false;
}

void PyrLK::track(const Pyramid& from, const Pyramid& to, std::span<const cv::Point2f> points, FlowField& out) {
  out.vectors.clear();
  if (points.empty()) return;
  // A header over the caller's points: no copy.
  const cv::Mat start(static_cast<int>(points.size()), 1, CV_32FC2, const_cast<cv::Point2f*>(points.data()));
  const cv::TermCriteria criteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, config_.max_iterations,
                                  config_.epsilon);
  cv::calcOpticalFlowPyrLK(from.levels, to.levels, start, next_points_, status_, errors_, config_.window,
                           std::min(from.size(), to.size()) - 1, criteria, 0, config_.min_eigen_threshold);
  const cv::Mat& image = to.levels.front();
  const float w = static_cast<float>(image.cols), h = static_cast<float>(image.rows);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const cv::Point2f e = next_points_[i];
    const bool inside =
        std::isfinite(e.x) && std::isfinite(e.y) && e.x >= 0 && e.y >= 0 && e.x <= w - 1 && e.y <= h - 1;
    const bool tracked = status_[i] != 0 && inside && supported(image, e);
    out.vectors.push_back({points[i], e, errors_[i], tracked});
  }
}

bool PyrLK::process(const cv::Mat& image, std::int64_t t_mid, std::span<const cv::Point2f> points, FlowField& out) {
  build_pyramid(image, current_);
  out.clear();
  const bool had_previous = has_previous_;
  if (had_previous) {
    track(previous_, current_, points, out);
    out.t_from = previous_t_;
    out.t_to = t_mid;
  }
  std::swap(previous_, current_);
  previous_t_ = t_mid;
  has_previous_ = true;
  return had_previous;
}

}  // namespace evalt
