#include "evalt/flow/flow_filter.hpp"

#include <algorithm>
#include <string>

#include "evalt/core/error.hpp"

namespace evalt {
namespace {

/// Quantile q of sorted values, linear interpolation between order statistics.
float quantile(const std::vector<float>& sorted, double q) noexcept {
  const double pos = q * static_cast<double>(sorted.size() - 1);
  const auto lo = static_cast<std::size_t>(pos);
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  const double frac = pos - static_cast<double>(lo);
  return static_cast<float>(sorted[lo] + frac * (sorted[hi] - sorted[lo]));
}

}  // namespace

FlowFilter::FlowFilter(Config config) : config_(config) {
  if (!(config_.max_magnitude_px > 0)) {
    throw ConfigError("FlowFilter: max_magnitude_px must be > 0, got " + number_text(config_.max_magnitude_px));
  }
  if (!(config_.iqr_factor >= 0)) {
    throw ConfigError("FlowFilter: iqr_factor must be >= 0, got " + number_text(config_.iqr_factor));
  }
  if (config_.min_vectors_for_iqr < 4) {
    throw ConfigError("FlowFilter: min_vectors_for_iqr must be >= 4, got " +
                      std::to_string(config_.min_vectors_for_iqr));
  }
}

void FlowFilter::select(const FlowField& flow, std::vector<std::uint32_t>& kept) {
  kept.clear();
  magnitudes_.clear();
  for (std::size_t i = 0; i < flow.vectors.size(); ++i) {
    const FlowVector& v = flow.vectors[i];
    if (!v.tracked) continue;
    const float m = v.magnitude();
    if (!(m <= config_.max_magnitude_px)) continue;
    kept.push_back(static_cast<std::uint32_t>(i));
    magnitudes_.push_back(m);
  }
  if (kept.size() < static_cast<std::size_t>(config_.min_vectors_for_iqr)) return;

  sorted_.assign(magnitudes_.begin(), magnitudes_.end());
  std::sort(sorted_.begin(), sorted_.end());
  const float q1 = quantile(sorted_, 0.25), q3 = quantile(sorted_, 0.75);
  const float iqr = q3 - q1;
  const float low = q1 - config_.iqr_factor * iqr, high = q3 + config_.iqr_factor * iqr;
  std::size_t out = 0;
  for (std::size_t i = 0; i < kept.size(); ++i) {
    if (magnitudes_[i] >= low && magnitudes_[i] <= high) kept[out++] = kept[i];
  }
  kept.resize(out);
}

}  // namespace evalt
