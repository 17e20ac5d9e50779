#pragma once
// Tukey's biweight, shared by the direction fits (not a public header).

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace evalt::detail {

/// A normal residual's sigma per median absolute value (1-D), and a two-dimensional normal
/// residual's sigma per median length (the Rayleigh median is sqrt(2 ln 2) sigma).
inline constexpr double sigma_per_median_1d = 1.4826, sigma_per_median_length_2d = 1 / 1.17741;

/// Tukey's biweight at 4.685 robust sigmas of `residuals` (`sigma_per_median` times their
/// median absolute value); an exact fit (scale 0) keeps all.
inline void tukey_weights(const std::vector<double>& residuals, std::vector<double>& scratch,
                          std::vector<double>& weights, double sigma_per_median = sigma_per_median_1d) {
  const std::size_t count = residuals.size();
  scratch.resize(count);
  for (std::size_t i = 0; i < count; ++i) scratch[i] = std::abs(residuals[i]);
  const auto mid = scratch.begin() + static_cast<std::ptrdiff_t>(count / 2);
  std::nth_element(scratch.begin(), mid, scratch.end());
  const double c = 4.685 * std::max(sigma_per_median * *mid, 1e-12);
  weights.resize(count);
  for (std::size_t i = 0; i < count; ++i) {
    const double u = residuals[i] / c;
    weights[i] = std::abs(u) < 1 ? (1 - u * u) * (1 - u * u) : 0.0;
  }
}

}  // namespace evalt::detail
