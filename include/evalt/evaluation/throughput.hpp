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
#include "evalt/core/event_source.hpp"
#include "evalt/core/samples.hpp"
#include "evalt/geometry/camera_model.hpp"
#include "evalt/pipeline/pipeline_config.hpp"

namespace evalt {

/// A denser stream of the same scene: each event repeated about `copies` times (or thinned,
/// below 1) at its own time, the copies in turn on the 3x3 neighbourhood of its pixel (kept
/// inside `resolution`). Neighbours, not the pixel itself: consecutive writes to one pixel
/// would make accumulation a chain of dependent read-modify-writes that no real stream has.
/// The fraction and the turn carry over between calls, so a stream densified in pieces is
/// the stream densified at once.
struct Densifier {
  double copies = 1;  ///< > 0
  cv::Size resolution;
  double carry = 0;
  unsigned turn = 0;

  /// Appends the densified `events` to `out`.
  void append(EventView events, EventBuffer& out);
};

/// `source`'s events densified by a `Densifier` as they are read (a study's `densify`).
class DensifiedEventSource final : public EventSource {
public:
  /// Throws `ConfigError` unless `copies` is in (0, 1000].
  DensifiedEventSource(EventSource& source, double copies, cv::Size resolution);
  bool read(EventBuffer& batch) override;

private:
  EventSource& source_;
  Densifier densify_;
  EventBuffer original_;
};

/// How a measurement replays its stream.
struct ThroughputConfig {
  /// Windows pushed before timing starts, >= 0: the first slices fill cold buffers, and `auto`
  /// shedding needs two to cut its cap and a third to bin the flow on a slow core.
  int warmup_slices = 3;
  std::int64_t packet_us = 1000;  ///< a driver's packet: events are pushed this many us at a time, >= 1
  double max_replay_bytes = 1.5 * 1024 * 1024 * 1024;  ///< past this, fewer slices are timed (at least `min_slices`)
  int min_slices = 5;
  int attempts = 3;         ///< a rate fails only when this many measurements of it fail, >= 1
  double tolerance = 0.03;  ///< bisection stops within this fraction of the rate, > 0
  /// A stand-in for a slower core: its speed as a fraction of this machine's core, 0.05..1.
  /// Every time measured is divided by it, as if each cost grew alike on that core, and
  /// automatic shedding aims at that share of its target load, which is what it would see
  /// there. Unlike a core shared with busy loops, this leaves out the scheduler's slices; nor
  /// does it model a small core's caches and memory.
  double core_speed = 1;
};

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
  int slices = 0;                              ///< measured (warm-up excluded)
  double mean_ms = 0, p99_ms = 0, max_ms = 0;  ///< wall time per window of input, everything included
  double slack_ms = 0;                         ///< window - mean
  double realtime_fraction = 0;                ///< of slices within their window
  double events = 0, events_used = 0;          ///< per slice, means: all, and accumulated (load shedding)
  double corner_budget = 0;                    ///< per slice, mean: below max_corners when `auto` cut it
  double binned = 0;                           ///< the share of slices whose flow `auto` binned 2x2
  double accumulate_ms = 0, detect_ms = 0, pyramid_ms = 0, track_ms = 0, derotate_ms = 0, estimate_ms = 0;
  bool realtime() const noexcept { return realtime_fraction >= 1.0; }
};

/// Replays `flight` densified to `meps` (each event repeated, or thinned, by rate / native
/// rate, at its own time and within one pixel of its place: the scene and its motion stay, only
/// the event count grows) through a fixed-window pipeline scheduled for `threads` threads
/// (`set_threads`; OpenCV gets threads - 1). The replay is built in memory first (at most
/// `how.max_replay_bytes`: beyond that fewer slices are timed, at least `how.min_slices`) and
/// pushed in packets of `how.packet_us`. Each
/// window is timed from its first packet's push to its last's: its accumulation plus the
/// completion of the slice before it, or the wait for the worker thread. `mean_ms` and the
/// rest describe those window times; the stage means come from the slices' own results.
ThroughputCase measure_throughput(const ReplayFlight& flight, const PipelineConfig& base, double meps,
                                  std::int64_t window_us, int threads, int slices = 15,
                                  const ThroughputConfig& how = {});

/// The highest rate (MEPS, within `how.tolerance`) at which every slice stays within its
/// window, by bisection between `low` and `high`; 0 when even `low` is not real time. A rate
/// counts as failed only if `how.attempts` measurements of it all fail: one preempted slice
/// on a shared machine is noise, not the pipeline's limit.
double max_realtime_meps(const ReplayFlight& flight, const PipelineConfig& base, std::int64_t window_us, int threads,
                         double low = 1, double high = 800, int slices = 15, const ThroughputConfig& how = {});

/// The first `max_span_us` of a flight's events (a second is plenty to replay; more would only
/// take memory) with its sensor logs.
ReplayFlight make_replay(const CameraModel& camera, EventSource& events, const FlightLogs& logs,
                         std::int64_t max_span_us = 1'000'000);

/// What `evalt bench` measures: every (window, threads, rate) case, then the real-time limit
/// per (window, threads).
struct ThroughputPlan {
  std::vector<double> rates_meps{5, 20, 50, 100, 200, 400};
  std::vector<double> windows_ms{10, 20};
  std::vector<int> threads{1};
  int slices = 15;               ///< timed per case
  double max_rate_meps = 4000;   ///< upper end of the bisection (two threads pass 1400 MEPS on a 2-core VM)
  double core_speed = 1;         ///< `ThroughputConfig::core_speed`
  PipelineConfig pipeline = {};  ///< the config measured (its slicing and threads are the plan's)
};

/// The limit for one (window, threads).
struct RealtimeLimit {
  double window_ms = 0;
  int threads = 1;
  double max_realtime_meps = 0;
};

struct ThroughputResults {
  std::vector<ThroughputCase> cases;
  std::vector<RealtimeLimit> limits;
};

/// Runs the plan with `plan.pipeline`; `on_case` and `on_limit`, when given, see
/// each result as soon as it is measured (for a table on the terminal).
ThroughputResults run_throughput_plan(const ReplayFlight& flight, const ThroughputPlan& plan,
                                      const std::function<void(const ThroughputCase&)>& on_case = {},
                                      const std::function<void(const RealtimeLimit&)>& on_limit = {});

/// The results as JSON: `cases` (objects with `window_ms, threads, meps, mean_ms, p99_ms,
/// slack_ms, realtime_fraction`, the stage means, `events`, `events_used`, `corner_budget` and `binned_fraction`) and
/// `max_realtime` (objects with `window_ms, threads, max_realtime_meps`).
std::string throughput_json(const ThroughputResults& results);

}  // namespace evalt
