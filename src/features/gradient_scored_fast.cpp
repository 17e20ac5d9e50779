#include "evalt/features/gradient_scored_fast.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>

#include <opencv2/features2d.hpp>

#include "evalt/core/error.hpp"

namespace evalt {
namespace {

/// A candidate as one integer, so that ranking is a plain integer comparison: the squared
/// Sobel magnitude above the inverted row and column. A larger key is a better corner; equal
/// scores go by row, then column, for a deterministic order. Squares order exactly as the
/// magnitudes do, and they fit 32 bits (at most 2 * 1020^2).
std::uint64_t candidate_key(const cv::Mat& image, int x, int y) noexcept {
  const std::uint8_t* above = image.ptr<std::uint8_t>(y - 1) + x;
  const std::uint8_t* row = image.ptr<std::uint8_t>(y) + x;
  const std::uint8_t* below = image.ptr<std::uint8_t>(y + 1) + x;
  const int gx = (above[1] + 2 * row[1] + below[1]) - (above[-1] + 2 * row[-1] + below[-1]);
  const int gy = (below[-1] + 2 * below[0] + below[1]) - (above[-1] + 2 * above[0] + above[1]);
  const auto squared = static_cast<std::uint64_t>(gx * gx + gy * gy);
  return squared << 32 | static_cast<std::uint64_t>(0xFFFF - y) << 16 | static_cast<std::uint64_t>(0xFFFF - x);
}

int key_x(std::uint64_t key) noexcept { return 0xFFFF - static_cast<int>(key & 0xFFFF); }
int key_y(std::uint64_t key) noexcept { return 0xFFFF - static_cast<int>((key >> 16) & 0xFFFF); }
/// The Sobel gradient magnitude.
float key_score(std::uint64_t key) noexcept { return std::sqrt(static_cast<float>(key >> 32)); }

}  // namespace

GradientScoredFast::GradientScoredFast(Config config) : config_(config), budget_(config.max_corners) {
  if (config_.threshold < 1 || config_.threshold > 254) {
    throw ConfigError("GradientScoredFast: threshold must be 1..254, got " + std::to_string(config_.threshold));
  }
  if (config_.max_corners < 1) {
    throw ConfigError("GradientScoredFast: max_corners must be >= 1, got " + std::to_string(config_.max_corners));
  }
  if (!(config_.min_distance_px >= 0.0f) || config_.min_distance_px > 1000.0f) {
    throw ConfigError("GradientScoredFast: min_distance_px must be 0..1000, got " +
                      number_text(config_.min_distance_px));
  }
  fast_ = cv::FastFeatureDetector::create(config_.threshold, config_.nonmax_suppression,
                                          cv::FastFeatureDetector::TYPE_9_16);
}

GradientScoredFast::~GradientScoredFast() = default;

void GradientScoredFast::set_corner_budget(int n) noexcept { budget_ = std::clamp(n, 1, config_.max_corners); }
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
    candidates_.push_back(candidate_key(edge_image, x, y));
  }

  if (config_.min_distance_px > 0.0f) {
    keep_spaced(corners, scores, edge_image.size());
    return;
  }
  const auto k = std::min<std::size_t>(candidates_.size(), static_cast<std::size_t>(budget_));
  const auto first_k = candidates_.begin() + static_cast<std::ptrdiff_t>(k);
  std::nth_element(candidates_.begin(), first_k, candidates_.end(), std::greater<>());
  std::sort(candidates_.begin(), first_k, std::greater<>());
  for (std::size_t i = 0; i < k; ++i) {
    corners.emplace_back(static_cast<float>(key_x(candidates_[i])), static_cast<float>(key_y(candidates_[i])));
    if (scores != nullptr) scores->push_back(key_score(candidates_[i]));
  }
}

void GradientScoredFast::keep_spaced(std::vector<cv::Point2f>& corners, std::vector<float>* scores, cv::Size size) {
  std::sort(candidates_.begin(), candidates_.end(), std::greater<>());
  // Cells of side r / sqrt(2) hold at most one kept corner each; a conflict can only lie in
  // the 5x5 cells around.
  const float r = config_.min_distance_px;
  const float cell = std::max(1.0f, r / std::sqrt(2.0f));
  const int cols = static_cast<int>(std::ceil(static_cast<float>(size.width) / cell));
  const int rows = static_cast<int>(std::ceil(static_cast<float>(size.height) / cell));
  const int reach = static_cast<int>(std::ceil(r / cell));
  grid_.assign(static_cast<std::size_t>(cols) * static_cast<std::size_t>(rows), -1);
  const float r2 = r * r;
  for (const std::uint64_t c : candidates_) {
    if (corners.size() >= static_cast<std::size_t>(budget_)) break;
    const int x = key_x(c), y = key_y(c);
    const int cx = static_cast<int>(static_cast<float>(x) / cell);
    const int cy = static_cast<int>(static_cast<float>(y) / cell);
    bool free = true;
    for (int gy = std::max(0, cy - reach); free && gy <= std::min(rows - 1, cy + reach); ++gy) {
      for (int gx = std::max(0, cx - reach); gx <= std::min(cols - 1, cx + reach); ++gx) {
        const std::int32_t other = grid_[static_cast<std::size_t>(gy * cols + gx)];
        if (other < 0) continue;
        const cv::Point2f d = corners[static_cast<std::size_t>(other)] - cv::Point2f(float(x), float(y));
        if (d.x * d.x + d.y * d.y < r2) {
          free = false;
          break;
        }
      }
    }
    if (!free) continue;
    grid_[static_cast<std::size_t>(cy * cols + cx)] = static_cast<std::int32_t>(corners.size());
    corners.emplace_back(static_cast<float>(x), static_cast<float>(y));
    if (scores != nullptr) scores->push_back(key_score(c));
  }
}

}  // namespace evalt
