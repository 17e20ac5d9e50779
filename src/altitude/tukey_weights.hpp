#pragma once
// Tukey's biweight, shared by the direction fits (not a public header).

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace evalt::detail {

/// Tukey's biweight at 4.685 robust sigmas of `residuals` (1.4826 times their median absolute
/// value); an exact fit (scale 0) keeps all.
inline void tukey_weights(const std::vector<double>& residuals, std::vector<double>& scratch,
                          std::vector<double>& weights) {
  const std::size_t count = residuals.size();
  scratch.resize(count);
  for (std::size_t i = 0; i < count; ++i) scratch[i] = std::abs(residuals[i]);
  const auto mid = scratch.begin() + static_cast<std::ptrdiff_t>(count / 2);
  std::nth_element(scratch.begin(), mid, scratch.end());
  const double c = 4.685 * std::max(1.4826 * *mid, 1e-12);
  weights.resize(count);
  for (std::size_t i = 0; i < count; ++i) {
    const double u = residuals[i] / c;
    weights[i] = std::abs(u) < 1 ? (1 - u * u) * (1 - u * u) : 0.0;
  }
}

}  // namespace evalt::detail
