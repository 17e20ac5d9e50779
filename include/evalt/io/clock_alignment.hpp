#pragma once
/// @file
/// The offset between two recorders' clocks from their gyros: the event camera's IMU and the
/// autopilot's see the same airframe rotate, so the magnitudes of their angular rates (which
/// do not depend on how each IMU is mounted) match once the clocks are aligned.

#include <cstdint>
#include <span>

#include "evalt/core/samples.hpp"

namespace evalt {

/// align_gyro_clocks' parameters.
struct ClockAlignmentConfig {
  std::int64_t search_us = 2'000'000;      ///< offsets tried: the guess +- this, us, > 0
  std::int64_t step_us = 1'000;            ///< the resampling grid, us, > 0
  std::int64_t max_span_us = 120'000'000;  ///< at most this much of the overlap is correlated, us
  /// What is correlated is the change of |gyro| over this much time: slow swings (a turn, a
  /// periodic manoeuvre) give broad, repeating peaks, while the changes align sharply; long
  /// enough that sensor noise does not drown them, us, > 0.
  std::int64_t change_us = 10'000;
  /// The correlation peak must reach this (normalised, 0..1)...
  double min_peak = 0.3;
  /// ...and exceed every other peak (outside its own lobe, which reaches at least
  /// `peak_separation_us` to each side) by this factor.
  double min_peak_ratio = 1.2;
  std::int64_t peak_separation_us = 50'000;
};

/// What align_gyro_clocks found.
struct ClockAlignment {
  std::int64_t offset_us = 0;  ///< add to `other`'s times to put them on `reference`'s clock
  double peak = 0;             ///< the normalised correlation at the offset, -1..1
  double next_peak = 0;        ///< the best correlation outside the peak's lobe
  double quality = 0;          ///< peak / next_peak (higher is more certain)
  bool ambiguous = true;       ///< the peak is too low, or another one is too close to it
};

/// Cross-correlates the change of |gyro| of `reference` and of `other` (shifted by `guess_us`, e.g. from GPS
/// time) over offsets within `search_us` of the guess, on a `step_us` grid refined to a
/// fraction of a step by a parabola through the peak. Both logs must be in time order. Throws
/// `ConfigError` for a bad config or when the logs do not overlap enough to correlate.
ClockAlignment align_gyro_clocks(std::span<const ImuSample> reference, std::span<const ImuSample> other,
                                 std::int64_t guess_us, const ClockAlignmentConfig& config = {});

}  // namespace evalt
