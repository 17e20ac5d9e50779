#pragma once
/// @file
/// The offset between two recorders' clocks from their gyros: the event camera's IMU and the
/// autopilot's see the same airframe rotate, so the magnitudes of their angular rates (which
/// do not depend on how each IMU is mounted) match once the clocks are aligned.

#include <cstdint>
#include <span>
#include <string>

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
  /// The drift of one clock against the other: the overlap is cut into windows this long, each
  /// correlated on its own near the offset found (within `drift_search_us` of its neighbour's),
  /// and a line is fitted through their offsets, us.
  std::int64_t drift_window_us = 20'000'000;
  std::int64_t drift_search_us = 20'000;
  /// The line is fitted only through at least 3 windows whose centres span this much: a
  /// shorter flight gets one offset (20 ppm over 35 s is 0.7 ms), us.
  std::int64_t min_drift_span_us = 35'000'000;
  /// A window's offset is measured to tens of us: one farther than this from the line is
  /// fooled (a repeated manoeuvre); if the line cannot be fitted within it, one offset is kept, us.
  std::int64_t max_drift_residual_us = 1'000;
  /// Crystal clocks drift by tens of ppm: a larger fit is a failure, ppm.
  double max_drift_ppm = 200;
};

/// What align_gyro_clocks found.
struct ClockAlignment {
  /// Add to `other`'s times at `anchor_us` (on `other`'s clock) to put them on `reference`'s;
  /// elsewhere `map()` adds the drift too.
  std::int64_t offset_us = 0;
  std::int64_t anchor_us = 0;
  double drift_ppm = 0;    ///< how much faster `reference`'s clock runs; 0 when not estimated
  int drift_windows = 0;   ///< windows the drift was fitted through (0: not estimated)
  double residual_us = 0;  ///< the largest distance of a window's offset from the fitted line
  std::string drift_note;  ///< why the drift was not estimated; empty when it was
  double peak = 0;         ///< the normalised correlation at the offset, -1..1
  double next_peak = 0;    ///< the best correlation outside the peak's lobe
  double quality = 0;      ///< peak / next_peak (higher is more certain)
  bool ambiguous = true;   ///< the peak is too low, or another one is too close to it
  /// `other`'s clock onto `reference`'s.
  ClockMap map() const { return {offset_us, drift_ppm, anchor_us}; }
};

/// Cross-correlates the change of |gyro| of `reference` and of `other` (shifted by `guess_us`, e.g. from GPS
/// time) over offsets within `search_us` of the guess, on a `step_us` grid refined to a
/// fraction of a step by a parabola through the peak; then the drift, from windows along the
/// whole overlap (see the config). Both logs must be in time order. Throws
/// `ConfigError` for a bad config or when the logs do not overlap enough to correlate.
ClockAlignment align_gyro_clocks(std::span<const ImuSample> reference, std::span<const ImuSample> other,
                                 std::int64_t guess_us, const ClockAlignmentConfig& config = {});

/// What `evalt run` tells a person of an alignment found from GPS time, then the gyros: two
/// lines, each ending in a newline, the offset (us) with the gyros' correlation and its margin
/// over the next peak, then the drift (ppm, and whose clock runs faster), the windows it was
/// fitted through and their largest residual (us), or why it was not estimated. The report's
/// `clock` (`ReportClock`) holds the same figures for programs.
std::string clock_alignment_text(const ClockAlignment& alignment);

}  // namespace evalt
