#pragma once
/// @file
/// Sparse optical flow between two slices: what the flow stage hands to derotation.

#include <cmath>
#include <cstdint>
#include <vector>

#include <opencv2/core/types.hpp>

namespace evalt {

/// One tracked feature between the previous slice's edge image and the current one.
struct FlowVector {
  cv::Point2f start;     ///< in the previous edge image, pixels
  cv::Point2f end;       ///< in the current edge image, pixels; meaningful only when tracked
  float error = 0.0f;    ///< LK residual (mean absolute intensity difference in the window)
  bool tracked = false;  ///< LK converged to a finite point inside the image

  cv::Point2f displacement() const noexcept { return end - start; }
  float magnitude() const noexcept { return std::hypot(end.x - start.x, end.y - start.y); }
};

/// The flow between two slices. Displacements become pixel velocities by dividing by the
/// interval between the slices' mid-times, never by a nominal window: consecutive slices may
/// differ in length (adaptive slicing) or be separated by skipped slices.
struct FlowField {
  std::vector<FlowVector> vectors;
  std::int64_t t_from = 0;  ///< mid-time of the previous slice, microseconds
  std::int64_t t_to = 0;    ///< mid-time of the current slice, microseconds

  /// Seconds between the two mid-times.
  double interval_s() const noexcept { return static_cast<double>(t_to - t_from) * 1e-6; }
  std::size_t tracked_count() const noexcept {
    std::size_t n = 0;
    for (const auto& v : vectors) n += v.tracked ? 1 : 0;
    return n;
  }
  /// Empties the field, keeping its capacity.
  void clear() noexcept {
    vectors.clear();
    t_from = t_to = 0;
  }
};

}  // namespace evalt
