#include "evalt/features/gradient_scored_fast.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include <opencv2/features2d.hpp>

#include "evalt/core/error.hpp"

namespace evalt {
namespace {

/// Better score first; equal scores by row, then column, for a deterministic order.
template <class C>
bool better(const C& a, const C& b) noexcept {
  if (a.score != b.score) return a.score > b.score;
  if (a.y != b.y) return a.y < b.y;
  return a.x < b.x;
}

/// Sobel gradient magnitude at one pixel (not on the border).
float sobel_magnitude(const cv::Mat& image, int x, int y) noexcept {
  const std::uint8_t* above = image.ptr<std::uint8_t>(y - 1) + x;
  const std::uint8_t* row = image.ptr<std::uint8_t>(y) + x;
  const std::uint8_t* below = image.ptr<std::uint8_t>(y + 1) + x;
  const int gx = (above[1] + 2 * row[1] + below[1]) - (above[-1] + 2 * row[-1] + below[-1]);
  const int gy = (below[-1] + 2 * below[0] + below[1]) - (above[-1] + 2 * above[0] + above[1]);
  return std::sqrt(static_cast<float>(gx * gx + gy * gy));
}

}  // namespace

GradientScoredFast::GradientScoredFast(Config config) : config_(config) {
  if (config_.threshold < 1 || config_.threshold > 254) {
    throw ConfigError("GradientScoredFast: threshold must be 1..254, got " + std::to_string(config_.threshold));
  }
  if (config_.max_corners < 1) {
    throw ConfigError("GradientScoredFast: max_corners must be >= 1, got " + std::to_string(config_.max_corners));
  }
  if (!(config_.min_distance_px >= 0.0f) || config_.min_distance_px > 1000.0f) {
    throw ConfigError("GradientScoredFast: min_distance_px must be 0..1000, got " +
                      std::to_string(config_.min_distance_px));
  }
  fast_ = cv::FastFeatureDetector::create(config_.threshold, config_.nonmax_suppression,
                                          cv::FastFeatureDetector::TYPE_9_16);
}

GradientScoredFast::~GradientScoredFast() = default;
GradientScoredFast::GradientScoredFast(GradientScoredFast&&) noexcept = default;
GradientScoredFast& GradientScoredFast::operator=(GradientScoredFast&&) noexcept = default;

void GradientScoredFast::detect(const cv::Mat& edge_image, std::vector<cv::Point2f>& corners,
                                std::vector<float>* scores) {
  corners.clear();
  if (scores != nullptr) scores->clear();
  if (edge_image.type() != CV_8UC1) {
    throw ConfigError("GradientScoredFast: the edge image must be CV_8UC1, got type " +
                      std::to_string(edge_image.type()));
  }
  if (edge_image.empty()) return;
  // The image is its own mask: corners only where events fell (thesis 4.3.2).
  fast_->detect(edge_image, keypoints_, edge_image);

  candidates_.clear();
  const int w = edge_image.cols, h = edge_image.rows;
  for (const cv::KeyPoint& kp : keypoints_) {
    const int x = static_cast<int>(kp.pt.x), y = static_cast<int>(kp.pt.y);
    if (x < 1 || y < 1 || x >= w - 1 || y >= h - 1) continue;
    candidates_.push_back({sobel_magnitude(edge_image, x, y), x, y});
  }

  if (config_.min_distance_px > 0.0f) {
    keep_spaced(corners, scores, edge_image.size());
    return;
  }
  const auto k = std::min<std::size_t>(candidates_.size(), static_cast<std::size_t>(config_.max_corners));
  const auto by_score = [](const Candidate& a, const Candidate& b) { return better(a, b); };
  std::nth_element(candidates_.begin(), candidates_.begin() + static_cast<std::ptrdiff_t>(k), candidates_.end(),
                   by_score);
  std::sort(candidates_.begin(), candidates_.begin() + static_cast<std::ptrdiff_t>(k), by_score);
  for (std::size_t i = 0; i < k; ++i) {
    corners.emplace_back(static_cast<float>(candidates_[i].x), static_cast<float>(candidates_[i].y));
    if (scores != nullptr) scores->push_back(candidates_[i].score);
  }
}

void GradientScoredFast::keep_spaced(std::vector<cv::Point2f>& corners, std::vector<float>* scores,
                                     cv::Size size) {
  std::sort(candidates_.begin(), candidates_.end(), [](const Candidate& a, const Candidate& b) { return better(a, b); });
  // Cells of side r / sqrt(2) hold at most one kept corner each; a conflict can only lie in
  // the 5x5 cells around.
  const float r = config_.min_distance_px;
  const float cell = std::max(1.0f, r / std::sqrt(2.0f));
  const int cols = static_cast<int>(std::ceil(static_cast<float>(size.width) / cell));
  const int rows = static_cast<int>(std::ceil(static_cast<float>(size.height) / cell));
  const int reach = static_cast<int>(std::ceil(r / cell));
  grid_.assign(static_cast<std::size_t>(cols) * static_cast<std::size_t>(rows), -1);
  const float r2 = r * r;
  for (const Candidate& c : candidates_) {
    if (corners.size() >= static_cast<std::size_t>(config_.max_corners)) break;
    const int cx = static_cast<int>(static_cast<float>(c.x) / cell);
    const int cy = static_cast<int>(static_cast<float>(c.y) / cell);
    bool free = true;
    for (int gy = std::max(0, cy - reach); free && gy <= std::min(rows - 1, cy + reach); ++gy) {
      for (int gx = std::max(0, cx - reach); gx <= std::min(cols - 1, cx + reach); ++gx) {
        const std::int32_t other = grid_[static_cast<std::size_t>(gy * cols + gx)];
        if (other < 0) continue;
        const cv::Point2f d = corners[static_cast<std::size_t>(other)] - cv::Point2f(float(c.x), float(c.y));
        if (d.x * d.x + d.y * d.y < r2) {
          free = false;
          break;
        }
      }
    }
    if (!free) continue;
    grid_[static_cast<std::size_t>(cy * cols + cx)] = static_cast<std::int32_t>(corners.size());
    corners.emplace_back(static_cast<float>(c.x), static_cast<float>(c.y));
    if (scores != nullptr) scores->push_back(c.score);
  }
}

}  // namespace evalt
