#pragma once
/// @file
/// The throughput harness behind `evalt bench`: the whole pipeline (slicing to altitude) fed
/// from memory at controlled event rates, and the highest rate at which every slice is processed
/// within its window.

#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "evalt/core/event.hpp"
#include "evalt/core/samples.hpp"
#include "evalt/geometry/camera_model.hpp"
#include "evalt/pipeline/pipeline.hpp"

namespace evalt {

/// A recorded stream to replay: events at their native rate and the sensors that go with them.
struct ReplayFlight {
  CameraModel camera;
  EventBuffer events;
  std::vector<ImuSample> imu;
  std::vector<TelemetrySample> telemetry;
  /// The densified replay, kept between measurements: a fresh gigabyte per case would spend
  /// more time in the kernel zeroing pages than in the pipeline.
  mutable EventBuffer scratch;
};

/// One (rate, window, threads) measurement.
struct ThroughputCase {
  double meps = 0;
  std::int64_t window_us = 0;
  int threads = 1;
  int slices = 0;                   ///< measured (warm-up excluded)
  double mean_ms = 0, p99_ms = 0, max_ms = 0;  ///< wall time per window of input, everything included
  double slack_ms = 0;              ///< window - mean
  double realtime_fraction = 0;     ///< of slices within their window
  double accumulate_ms = 0, detect_ms = 0, pyramid_ms = 0, track_ms = 0, derotate_ms = 0, estimate_ms = 0;
  bool realtime() const noexcept { return realtime_fraction >= 1.0; }
};

/// Replays `flight` densified to `meps` (each event repeated, or thinned, by rate / native
/// rate, at its own time and within one pixel of its place: the scene and its motion stay, only
/// the event count grows) through a fixed-window pipeline scheduled for `threads` threads
/// (`set_threads`; OpenCV gets threads - 1). The replay is built in memory first (at most
/// 1.5 GiB: beyond that fewer slices are timed, at least 5) and pushed in 1 ms packets. Each
/// window is timed from its first packet's push to its last's: its accumulation plus the
/// completion of the slice before it, or the wait for the worker thread. `mean_ms` and the
/// rest describe those window times; the stage means come from the slices' own results.
ThroughputCase measure_throughput(const ReplayFlight& flight, const PipelineConfig& base, double meps,
                                  std::int64_t window_us, int threads, int slices = 15);

/// The highest rate (MEPS, within 3 %) at which every slice stays within its window, by
/// bisection between `low` and `high`; 0 when even `low` is not real time. A rate counts as
/// failed only if three measurements of it all fail.
double max_realtime_meps(const ReplayFlight& flight, const PipelineConfig& base, std::int64_t window_us, int threads,
                         double low = 1, double high = 800, int slices = 15);

}  // namespace evalt
